# api/: the one JSON codec shared by the CLI and (later) the server.
add_library(hexapod_api json_codec.cpp experiments_codec.cpp lcnn_codec.cpp)
target_link_libraries(hexapod_api PUBLIC hexapod_engine hexapod_experiments nlohmann_json::nlohmann_json)
hexapod_target_defaults(hexapod_api)
