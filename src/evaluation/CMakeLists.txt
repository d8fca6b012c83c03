find_package(nlohmann_json 3 REQUIRED)
oe3d_add_module(evaluation DEPS learning LIBS nlohmann_json::nlohmann_json)
