# The self-contained radbake_core for Blender's extension wheels (included from
# CMakeLists.txt when RADBAKE_PORTABLE is on).  One module per Python ABI, all from one
# radcore: RADBAKE_PYTHON_INCLUDES lists "311=/usr/include/python3.11;313=<dir>" (headers
# only: an extension module never links libpython), RADBAKE_PYBIND11_INCLUDE the pybind11
# headers (2.13 or newer for Python 3.13).  libstdc++ is linked statically and every symbol
# but PyInit_radbake_core is local, so the module needs nothing but glibc 2.28 (blender.org's
# floor: portable/glibc_shims.cpp binds what is newer to older versions), libgcc_s and libEGL
# (which libepoxy opens at run time) and cannot clash with Blender's own libraries.
set(RADBAKE_PYTHON_INCLUDES "" CACHE STRING "tag=include dir pairs, e.g. 311=/usr/include/python3.11")
set(RADBAKE_PYBIND11_INCLUDE "" CACHE PATH "pybind11 headers (the folder holding pybind11/)")
if(NOT RADBAKE_PYTHON_INCLUDES OR NOT EXISTS "${RADBAKE_PYBIND11_INCLUDE}/pybind11/pybind11.h")
  message(FATAL_ERROR "RADBAKE_PORTABLE needs RADBAKE_PYTHON_INCLUDES and RADBAKE_PYBIND11_INCLUDE")
endif()
target_compile_options(radcore PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden)
# The glibc functions portable/glibc_shims.cpp binds to their pre-2.29 versions (its comment
# says why; .ci/make_wheel.py checks that nothing newer is left).
set(RADBAKE_GLIBC_WRAPS pthread_create pthread_join pthread_detach pthread_once pthread_key_create
    pthread_key_delete pthread_getspecific pthread_setspecific pthread_rwlock_rdlock
    pthread_rwlock_wrlock pthread_rwlock_unlock sem_init sem_destroy sem_wait sem_trywait sem_post
    sem_getvalue dlopen dlsym dlerror log exp pow stat fstat64 pthread_cond_clockwait)
set(glibc_wrap_options "")
foreach(name IN LISTS RADBAKE_GLIBC_WRAPS)
  list(APPEND glibc_wrap_options "-Wl,--wrap=${name}")
endforeach()
# Before glibc 2.34 the GLIBC_2.2.5 pthread and dl functions live in these two; 2.34+ keep
# them as empty stubs, so naming them costs nothing there.
find_file(RADBAKE_LIBPTHREAD0 libpthread.so.0 PATHS /lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH REQUIRED)
find_file(RADBAKE_LIBDL2 libdl.so.2 PATHS /lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH REQUIRED)
foreach(entry IN LISTS RADBAKE_PYTHON_INCLUDES)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 tag)
  list(GET parts 1 include)
  set(target radbake_core_cp${tag})
  add_library(${target} MODULE ${PY_SOURCES} ${CMAKE_SOURCE_DIR}/native/python/portable/glibc_shims.cpp)
  # pyconfig.h sits in a multiarch folder on Debian (/usr/include/x86_64-linux-gnu/python3.X).
  string(REGEX REPLACE "/include/(python[0-9.]+)$" "/include/${CMAKE_LIBRARY_ARCHITECTURE}/\\\\1"
         arch_include "${include}")
  target_include_directories(${target} SYSTEM PRIVATE ${RADBAKE_PYBIND11_INCLUDE} ${include}
                             ${arch_include})
  target_compile_options(${target} PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden)
  target_link_libraries(${target} PRIVATE radcore)
  # libgcc stays shared: its static unwinder wants glibc 2.35 (_dl_find_object), and
  # libgcc_s.so.1 is on every glibc system (glibc itself loads it for thread cancellation).
  target_link_options(${target} PRIVATE -static-libstdc++ -Wl,--exclude-libs,ALL -Wl,--version-script=${CMAKE_SOURCE_DIR}/native/python/module.map
                      ${glibc_wrap_options})
  target_link_libraries(${target} PRIVATE -Wl,--no-as-needed ${RADBAKE_LIBPTHREAD0} ${RADBAKE_LIBDL2} -Wl,--as-needed)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME radbake_core
    SUFFIX ".cpython-${tag}-x86_64-linux-gnu.so"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/cp${tag})
endforeach()
