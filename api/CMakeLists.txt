# api/: the one JSON codec shared by the CLI and (later) the server.
add_library(hexapod_api json_codec.cpp experiments_codec.cpp lcnn_codec.cpp session_codec.cpp
                        evolution_codec.cpp)
target_link_libraries(hexapod_api PUBLIC hexapod_engine hexapod_experiments nlohmann_json::nlohmann_json)
hexapod_target_defaults(hexapod_api)

# JSON Schema validation (api/schema.hpp): every api/schemas/*.json is embedded into the binary by
# a generated .cpp, rebuilt whenever a schema file changes (a new file re-runs CMake by itself).
file(GLOB schema_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schemas/*.json)
set(embedded_schemas ${CMAKE_CURRENT_BINARY_DIR}/generated/api/embedded_schemas.cpp)
add_custom_command(
  OUTPUT ${embedded_schemas}
  COMMAND ${CMAKE_COMMAND} "-DSCHEMAS=${schema_files}" -DOUT=${embedded_schemas}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  DEPENDS ${schema_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  COMMENT "Embedding api/schemas/*.json"
  VERBATIM)
target_sources(hexapod_api PRIVATE schema.cpp ${embedded_schemas})
# valijson reports a broken schema by exception rather than abort(). GCC 12 warns about its JSON
# pointer code with a false -Wrestrict (GCC bug 105329).
target_compile_definitions(hexapod_api PRIVATE VALIJSON_USE_EXCEPTIONS=1)
set_source_files_properties(schema.cpp PROPERTIES COMPILE_OPTIONS -Wno-restrict)
