# The layer test: every #include "runtime/<layer>/..." in runtime/ must follow the graph that
# cmake/AttslamLayers.cmake declared (a file of layer X includes only X's own headers and those of the layers X
# names), every folder of runtime/ must be a declared layer, and nothing under kernels/ may include runtime/.
#
#   cmake -DGRAPH=<build>/attslam_layers.cmake -DSOURCE_DIR=<tree with runtime/ and kernels/> -P check_layers.cmake
#
# Prints every violation with file, line and the edge it would need, then fails; prints a one-line summary when
# the tree is clean.
cmake_minimum_required(VERSION 3.25)
foreach(var GRAPH SOURCE_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_layers.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${GRAPH}")
  message(FATAL_ERROR "check_layers.cmake: layer graph ${GRAPH} not found (it is written when CMake configures)")
endif()
include("${GRAPH}")
get_filename_component(SOURCE_DIR "${SOURCE_DIR}" ABSOLUTE)

set(violations)
set(checked_files 0)
set(checked_includes 0)

# Appends to `violations` one line per include of runtime/ in `file` that `allowed` does not cover. `allowed` is
# a list of layer names, or the single word NONE for a file that may not include runtime/ at all.
function(check_file file relative allowed)
  file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]runtime/")
  set(found ${violations})
  set(count ${checked_includes})
  if(lines)
    # Line numbers: file(STRINGS) drops them, so search the whole text once per offending include.
    file(READ "${file}" text)
  endif()
  foreach(line IN LISTS lines)
    math(EXPR count "${count} + 1")
    if(NOT line MATCHES "runtime/([A-Za-z0-9_]+)/")
      list(APPEND found "${relative}: `${line}` includes a file directly under runtime/, which belongs to no layer")
      continue()
    endif()
    set(target_layer "${CMAKE_MATCH_1}")
    if(allowed STREQUAL "NONE" OR NOT target_layer IN_LIST allowed)
      string(FIND "${text}" "${line}" offset)
      string(SUBSTRING "${text}" 0 ${offset} before)
      string(REGEX MATCHALL "\n" newlines "${before}")
      list(LENGTH newlines line_number)
      math(EXPR line_number "${line_number} + 1")
      string(STRIP "${line}" shown)
      if(allowed STREQUAL "NONE")
        list(APPEND found "${relative}:${line_number}: `${shown}`: kernels/ may not include runtime/")
      else()
        list(JOIN allowed ", " allowed_text)
        list(APPEND found
             "${relative}:${line_number}: `${shown}`: its layer does not link layer '${target_layer}' (it may include: ${allowed_text})")
      endif()
    endif()
  endforeach()
  set(violations ${found} PARENT_SCOPE)
  set(checked_includes ${count} PARENT_SCOPE)
endfunction()

file(GLOB layer_dirs LIST_DIRECTORIES true RELATIVE "${SOURCE_DIR}/runtime" "${SOURCE_DIR}/runtime/*")
foreach(dir IN LISTS layer_dirs)
  if(NOT IS_DIRECTORY "${SOURCE_DIR}/runtime/${dir}")
    continue()
  endif()
  if(NOT dir IN_LIST ATTSLAM_LAYERS)
    list(JOIN ATTSLAM_LAYERS ", " declared_text)
    list(APPEND violations
         "runtime/${dir}/: not a declared layer (declare it with attslam_add_layer in its CMakeLists.txt, declared: ${declared_text})")
    continue()
  endif()
  set(allowed ${dir} ${ATTSLAM_LAYER_${dir}})
  file(GLOB_RECURSE files RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/runtime/${dir}/*.h" "${SOURCE_DIR}/runtime/${dir}/*.cc")
  foreach(f IN LISTS files)
    math(EXPR checked_files "${checked_files} + 1")
    check_file("${SOURCE_DIR}/${f}" "${f}" "${allowed}")
  endforeach()
endforeach()

file(GLOB_RECURSE kernel_files RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/kernels/*.h" "${SOURCE_DIR}/kernels/*.cc")
foreach(f IN LISTS kernel_files)
  math(EXPR checked_files "${checked_files} + 1")
  check_file("${SOURCE_DIR}/${f}" "${f}" "NONE")
endforeach()

list(LENGTH violations n)
list(LENGTH ATTSLAM_LAYERS layers)
if(n GREATER 0)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "layer test: ${n} violation(s) of the layer graph (cmake/AttslamLayers.cmake):\n  ${text}\n")
endif()
message(STATUS "layer test: ${checked_files} files, ${checked_includes} includes of runtime/, ${layers} layers: "
               "every include follows the graph")
