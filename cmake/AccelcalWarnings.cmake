# SPDX-License-Identifier: MIT
# Warning sets. Host code gets the common set; the core and every translation
# unit that compiles core headers also gets -Wconversion -Wdouble-promotion,
# because on a Cortex-M4F an unnoticed float->double promotion runs in
# software and an unnoticed narrowing loses precision silently.
set(ACCELCAL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
set(ACCELCAL_CORE_WARNINGS ${ACCELCAL_WARNINGS} -Wconversion -Wsign-conversion -Wdouble-promotion)
if(ACCELCAL_WERROR)
  list(APPEND ACCELCAL_WARNINGS -Werror)
  list(APPEND ACCELCAL_CORE_WARNINGS -Werror)
endif()

# Eigen and Ceres are included as system headers (their own warnings are not
# ours); our headers are not.
function(accelcal_host_warnings target)
  target_compile_options(${target} PRIVATE ${ACCELCAL_WARNINGS})
endfunction()
function(accelcal_core_warnings target)
  target_compile_options(${target} PRIVATE ${ACCELCAL_CORE_WARNINGS})
endfunction()
