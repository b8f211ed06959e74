# The Linux port (ports/README.md): SocketCAN bus, monotonic clock, the timerfd/epoll loop, real-time
# settings, the candump log. Depends on hal/ only; the programs (sixdof-host, sixdof-drivesim,
# sixdof-ctl) have their main in tools/.
add_library(sixdof_linux STATIC socketcan_bus.cpp candump_log.cpp line_file.cpp periodic_loop.cpp stderr_log.cpp)
target_include_directories(sixdof_linux PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sixdof_linux PUBLIC sixdof_hal)
sixdof_warnings(sixdof_linux)
