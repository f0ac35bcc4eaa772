add_library(quadplan_agents
  config_node.cpp
  message_text.cpp
  fields.cpp
  scenario.cpp
  scenario_fields.cpp
  episode_scenario.cpp
  scenario_text.cpp
  quadrotor.cpp
  environment.cpp
  planning_model.cpp
  interval_model.cpp
  yaml_json.cpp)
target_link_libraries(quadplan_agents PUBLIC quadplan_world yaml-cpp nlohmann_json::nlohmann_json)
