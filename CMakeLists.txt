cmake_minimum_required(VERSION 3.20)
project(radbake LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ccache where it is installed: CI builds a fresh clone and each Blender chroot rebuilds the
# same sources on every run (~70 s here, 120-150 s in a chroot beside the other lane). The base
# directory makes its hashes independent of where the clone lies, so a clone elsewhere hits.
find_program(RADBAKE_CCACHE ccache)
if(RADBAKE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
      ${RADBAKE_CCACHE})
endif()

# RADBAKE_PORTABLE: the self-contained module for Blender's extension wheels (issue 12):
# static libraries from .ci/portable_deps.sh, one module per Python in
# RADBAKE_PYTHON_INCLUDES, no tests (native/python/portable.cmake; .ci/package.sh runs it).
option(RADBAKE_PORTABLE "self-contained modules for the extension's wheels" OFF)
if(RADBAKE_PORTABLE)
  set(CMAKE_FIND_LIBRARY_SUFFIXES .a)
  set(PKG_CONFIG_USE_CMAKE_PREFIX_PATH ON)
else()
  # Debian's interpreter: the one Debian's Blender 3.4 embeds (see DESIGN.md).
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  find_package(GTest REQUIRED)
endif()
find_package(OpenEXR CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)

# Shaders are embedded at build time: the installed module never reads the source tree.
file(GLOB RADBAKE_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.vert
     ${CMAKE_SOURCE_DIR}/shaders/*.frag ${CMAKE_SOURCE_DIR}/shaders/*.comp
     ${CMAKE_SOURCE_DIR}/shaders/*.tesc ${CMAKE_SOURCE_DIR}/shaders/*.tese
     ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
set(SHADER_CPP ${CMAKE_BINARY_DIR}/generated/shader_sources.cpp)
add_custom_command(
  OUTPUT ${SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_CPP} -DDIR=${CMAKE_SOURCE_DIR}/shaders
          -P ${CMAKE_SOURCE_DIR}/native/gpu/embed_shaders.cmake
  DEPENDS ${RADBAKE_SHADERS} ${CMAKE_SOURCE_DIR}/native/gpu/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders")

file(GLOB RADCORE_SOURCES CONFIGURE_DEPENDS
     native/core/*.cpp native/photometry/*.cpp native/atlas/*.cpp native/gpu/*.cpp
     native/io/*.cpp native/reference/*.cpp)
add_library(radcore STATIC ${RADCORE_SOURCES} ${SHADER_CPP})
target_include_directories(radcore PUBLIC ${CMAKE_SOURCE_DIR}/native)
target_link_libraries(radcore PUBLIC PkgConfig::EPOXY OpenEXR::OpenEXR PNG::PNG Threads::Threads)
target_compile_options(radcore PRIVATE -Wall -Wextra)

file(GLOB PY_SOURCES CONFIGURE_DEPENDS native/python/*.cpp)
if(RADBAKE_PORTABLE)
  include(native/python/portable.cmake)
  return()
endif()
pybind11_add_module(radbake_core ${PY_SOURCES})
target_link_libraries(radbake_core PRIVATE radcore)
set_target_properties(radbake_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

enable_testing()
file(GLOB NATIVE_TESTS CONFIGURE_DEPENDS tests/native/*.cpp)
add_executable(radcore_tests ${NATIVE_TESTS})
target_link_libraries(radcore_tests PRIVATE radcore GTest::gtest GTest::gtest_main)
target_compile_definitions(radcore_tests PRIVATE
  RADBAKE_PHOTOMETRY_DIR="${CMAKE_SOURCE_DIR}/../shared/photometry")
include(GoogleTest)
gtest_discover_tests(radcore_tests DISCOVERY_TIMEOUT 60)

# Installable Blender add-on zip: the add-on package plus the compiled module beside it,
# the layout Preferences ▸ Add-ons ▸ Install expects (one top-level folder "radbake").
set(ADDON_STAGE ${CMAKE_BINARY_DIR}/addon_stage)
add_custom_target(addon_zip ALL
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_SOURCE_DIR}/addon ${ADDON_STAGE}/radbake
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ADDON_STAGE}/radbake/__pycache__
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:radbake_core> ${ADDON_STAGE}/radbake/
  COMMAND ${CMAKE_COMMAND} -E chdir ${ADDON_STAGE} ${CMAKE_COMMAND} -E tar cf
          ${CMAKE_BINARY_DIR}/radbake-addon.zip --format=zip radbake
  DEPENDS radbake_core
  COMMENT "Packaging build/radbake-addon.zip")
