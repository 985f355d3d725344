# A firmware-style consumer of a generated controller, as a firmware team would use it: the
# committed output folder is added as it is, and the loop links the library target it defines.
#   cmake -S examples/firmware -B build && cmake --build build && ./build/firmware_loop
cmake_minimum_required(VERSION 3.13)
project(hons_firmware_example LANGUAGES C)

# every warning is an error, for this project's code and for the generated controller alike
add_compile_options(-Wall -Wextra -Werror)

add_subdirectory("${CMAKE_CURRENT_SOURCE_DIR}/../../generated/example1" example1)

add_executable(firmware_loop main.c)
set_target_properties(firmware_loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(firmware_loop PRIVATE example1_controller)
