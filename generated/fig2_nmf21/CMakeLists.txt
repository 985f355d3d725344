# The CMake build of a folder of hons-codegen 0.1.0 output (the same file for every spec).
# Each NAME.cmake here (one per spec generated into this folder) defines the static library
# NAME_controller (C99, links m, its include directory exported) and, when this folder is the
# top-level project, the verification simulation NAME_sim. Use it from a firmware project:
#   add_subdirectory(path/to/this/folder hons_controllers)
#   target_link_libraries(app PRIVATE NAME_controller)
# DO NOT EDIT: regenerate with `hons-codegen generate`.
cmake_minimum_required(VERSION 3.13)
project(hons_codegen_controllers LANGUAGES C)

file(GLOB _hons_codegen_specs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
list(SORT _hons_codegen_specs)
foreach(_hons_codegen_spec IN LISTS _hons_codegen_specs)
  include("${_hons_codegen_spec}")
endforeach()
