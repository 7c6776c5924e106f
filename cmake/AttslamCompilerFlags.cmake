# Warnings for our own targets, and the per-ISA flags that SIMD source files carry themselves.
# No flag tunes the build for the host CPU: each ISA file gets its own flags and is picked at run time, so one x86-64
# binary runs on any x86-64 and the ARM build cross-compiles.
add_library(attslam_warnings INTERFACE)
target_compile_options(attslam_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
    -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2 (GCC PR 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

set(ATTSLAM_ARCH_X86 OFF)
set(ATTSLAM_ARCH_ARM64 OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(ATTSLAM_ARCH_X86 ON)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(ATTSLAM_ARCH_ARM64 ON)
endif()

# Flags a per-ISA translation unit is compiled with. Only files named *_avx2.cc, *_neon.cc, ... get them.
set(ATTSLAM_FLAGS_AVX2 -mavx2 -mfma -mbmi -mbmi2 -mpopcnt -mf16c)
set(ATTSLAM_FLAGS_AVXVNNI ${ATTSLAM_FLAGS_AVX2} -mavxvnni)
set(ATTSLAM_FLAGS_AVX512VNNI ${ATTSLAM_FLAGS_AVX2} -mavx512f -mavx512bw -mavx512vl -mavx512vnni)
set(ATTSLAM_FLAGS_NEON "")                        # NEON (ASIMD) is baseline on every aarch64 core
set(ATTSLAM_FLAGS_NEON_DOTPROD -march=armv8.2-a+dotprod)

# attslam_isa_sources(<target> <isa> <files...>): add files compiled with that ISA's flags only.
function(attslam_isa_sources target isa)
  string(TOUPPER "${isa}" isa_upper)
  set(flags "${ATTSLAM_FLAGS_${isa_upper}}")
  target_sources(${target} PRIVATE ${ARGN})
  if(flags)
    set_source_files_properties(${ARGN} TARGET_DIRECTORY ${target} PROPERTIES COMPILE_OPTIONS "${flags}")
  endif()
endfunction()
