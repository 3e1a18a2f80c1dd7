add_library(cobot_guard_warnings INTERFACE)
target_compile_options(cobot_guard_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wold-style-cast
    $<$<BOOL:${COBOT_GUARD_WERROR}>:-Werror>>)
