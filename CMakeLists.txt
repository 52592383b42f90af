cmake_minimum_required(VERSION 3.18...3.31)
project(${SKBUILD_PROJECT_NAME} VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# Every .cpp under src/native is part of the one extension module primalctl._native.
file(GLOB_RECURSE PRIMALCTL_NATIVE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/native/*.cpp")
nanobind_add_module(_native NB_STATIC ${PRIMALCTL_NATIVE_SOURCES})
target_include_directories(_native PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src/native")
target_compile_options(_native PRIVATE -O3 -Wall -Wextra)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/native/expert")
  target_compile_definitions(_native PRIVATE PRIMALCTL_WITH_EXPERT=1)
endif()
target_compile_definitions(_native PRIVATE PRIMALCTL_VERSION="${SKBUILD_PROJECT_VERSION}")
install(TARGETS _native LIBRARY DESTINATION primalctl)
