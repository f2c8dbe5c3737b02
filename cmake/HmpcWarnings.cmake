# hmpc::warnings carries the warning flags (and -Werror when HMPC_WARNINGS_AS_ERRORS is on) and the
# sanitizer flags of HMPC_SANITIZE. Every target of the project links it PRIVATE.
add_library(hmpc_warnings INTERFACE)
add_library(hmpc::warnings ALIAS hmpc_warnings)
target_compile_options(hmpc_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual -Wswitch
  $<$<BOOL:${HMPC_WARNINGS_AS_ERRORS}>:-Werror>)

if(HMPC_SANITIZE)
  # Applied globally so that every object, including GoogleTest's main, is instrumented alike.
  add_compile_options(-fsanitize=${HMPC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HMPC_SANITIZE})
  # Eigen stops trusting glibc's 16-byte malloc alignment under AddressSanitizer and switches to
  # its own offset allocations, while the uninstrumented OMPL frees Eigen storage with plain
  # free(): a bad-free. glibc's and ASan's malloc are both 16-byte aligned on 64-bit Linux, so
  # keep Eigen's normal allocation, matching the libraries we link.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
