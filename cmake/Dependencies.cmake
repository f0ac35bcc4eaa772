# All third-party libraries, found once. See shared notes on Debian's quirks.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(octomap REQUIRED)
find_package(dynamicEDT3D REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
# Off-screen GL: OSMesa directly, never libGL (shared notes, OSMesa pitfalls).
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

# Bullet's own CMake config is broken on Debian (relative include path, missing
# BulletInverseDynamics): find the double-precision libraries directly.
find_path(BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(BULLET_${lib}_LIBRARY ${lib}-float64 REQUIRED)
endforeach()
add_library(quadplan_bullet INTERFACE)
target_include_directories(quadplan_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
target_compile_definitions(quadplan_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(quadplan_bullet INTERFACE
  ${BULLET_BulletDynamics_LIBRARY} ${BULLET_BulletCollision_LIBRARY} ${BULLET_LinearMath_LIBRARY})

# OctoMap's config exports include dirs as variables, not on the targets.
add_library(quadplan_octomap INTERFACE)
target_include_directories(quadplan_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS} ${DYNAMICEDT3D_INCLUDE_DIRS})
target_link_libraries(quadplan_octomap INTERFACE ${DYNAMICEDT3D_LIBRARIES} ${OCTOMAP_LIBRARIES})

if(QUADPLAN_LEARNING)
  # Torch's config adds -D_GLIBCXX_USE_CXX11_ABI=1 (matches g++ 12) and its own C++14 flag, which
  # our C++20 setting overrides.
  find_package(Torch REQUIRED)
endif()
