add_library(quadplan_world
  distance_field.cpp
  motion.cpp
  variates.cpp
  obstacles.cpp
  physics_scene.cpp
  collision_scene.cpp
  occupancy_map.cpp
  world.cpp)
target_include_directories(quadplan_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadplan_world
  PUBLIC Eigen3::Eigen
  PRIVATE quadplan_bullet fcl quadplan_octomap)
