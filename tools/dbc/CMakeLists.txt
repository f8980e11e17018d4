# tools/dbc/: a generic DBC reader (library momenta_dbc) and the CLI momenta-dbc-decode that
# turns a candump -L log into JSON lines (tools/dbc/README.md). Host only.
find_package(nlohmann_json 3 REQUIRED)

add_library(momenta_dbc STATIC src/dbc.cpp)
target_include_directories(momenta_dbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
momenta_tool_flags(momenta_dbc)

add_executable(momenta-dbc-decode src/decode_main.cpp)
target_link_libraries(momenta-dbc-decode PRIVATE momenta_dbc nlohmann_json::nlohmann_json)
momenta_tool_flags(momenta-dbc-decode)

# ./momenta can-budget: frame times, bus load and worst-case response times of a configuration
# (protocol bus_budget.h) with the frame sizes of the DBC.
add_executable(momenta-can-budget src/can_budget_main.cpp)
target_link_libraries(momenta-can-budget PRIVATE momenta_dbc momenta_can_catalogue)
target_compile_definitions(momenta-can-budget PRIVATE MOMENTA_CAN_DBC="${MOMENTA_CAN_DBC}")
momenta_tool_flags(momenta-can-budget)
