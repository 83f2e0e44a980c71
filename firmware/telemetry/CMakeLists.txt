# firmware/telemetry: the non-blocking telemetry path (SPSC queue → drain thread → sink).
# The queue and record are header-only; the JSON-lines sink and the drain thread are here.
add_library(parallax_telemetry STATIC jsonl_sink.cpp telemetry_drain.cpp)
target_include_directories(parallax_telemetry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parallax_telemetry PUBLIC parallax_exec parallax_control parallax_mapping
                      Threads::Threads)
