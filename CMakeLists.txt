cmake_minimum_required(VERSION 3.25)
project(jamlab VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compile

# Release by default: the main job is a simulation, not a debug session.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Determinism contract, rule 4: no fused multiply-add contraction, never fast-math.
# These flags are recorded in every ledger (see ledger/provenance).
set(JAMLAB_DETERMINISM_FLAGS -ffp-contract=off -fno-fast-math)
add_compile_options(-Wall -Wextra ${JAMLAB_DETERMINISM_FLAGS})
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # -O2 rather than -O3: same speed on the hot loop here, smaller code.
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
endif()

# Sanitizers for every target, core included (scripts/test.sh builds
# build-asan/ with address,undefined and runs the whole suite there).
# UBSan halts at the first finding (-fno-sanitize-recover): a report that
# lets the test go on and pass would be lost in the log.
set(JAMLAB_SANITIZE "" CACHE STRING
    "Sanitizers for all targets: empty, or a comma-separated list of 'address' and 'undefined'")
set_property(CACHE JAMLAB_SANITIZE PROPERTY STRINGS "" "address" "undefined" "address,undefined")
if(NOT JAMLAB_SANITIZE STREQUAL "")
  string(REPLACE "," ";" _jamlab_sanitizers "${JAMLAB_SANITIZE}")
  foreach(_s IN LISTS _jamlab_sanitizers)
    if(NOT _s MATCHES "^(address|undefined)$")
      message(FATAL_ERROR "JAMLAB_SANITIZE: '${_s}' is not 'address' or 'undefined' (got '${JAMLAB_SANITIZE}')")
    endif()
  endforeach()
  add_compile_options(-fsanitize=${JAMLAB_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${JAMLAB_SANITIZE})
  if("undefined" IN_LIST _jamlab_sanitizers)
    add_compile_options(-fno-sanitize-recover=all)
    add_link_options(-fno-sanitize-recover=all)
  endif()
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

option(JAMLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(JAMLAB_BUILD_BENCH "Build tests/bench (Google Benchmark, peer drivers)" ON)

add_subdirectory(core)
add_subdirectory(ledger)
add_subdirectory(analysis)
add_subdirectory(experiments)

if(JAMLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
