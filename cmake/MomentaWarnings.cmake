# Product-code warning and language flags (docs/STYLE.md: stricter rules for product code).
# momenta_product_flags(target): -Wall -Wextra -Werror, no exceptions, no RTTI.
function(momenta_product_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wshadow
                         $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()

# Host tools (codegen, test helpers): warnings as errors, exceptions allowed.
function(momenta_tool_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()
