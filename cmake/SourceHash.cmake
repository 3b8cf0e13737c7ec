# vapr_source_hash(<target> <name> <symbol> <files...>): gives <target> the generated header
# vapr/generated/<name>_hash.h, which defines `vapr::generated::<symbol>` as
# "sha256:<16 hex digits>" over the files' repository-relative names and contents. The header
# is regenerated at build time whenever one of the files changes, so a state file keyed by it
# (search state, rtl-verify state) follows the sources that shape its results, not the binary.
set(VAPR_SOURCE_HASH_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/write_source_hash.cmake)

function(vapr_source_hash target name symbol)
  set(dir ${CMAKE_BINARY_DIR}/generated)
  set(header ${dir}/vapr/generated/${name}_hash.h)
  set(list_file ${dir}/${name}_hash_files.txt)
  set(relative "")
  foreach(f IN LISTS ARGN)
    file(RELATIVE_PATH r ${PROJECT_SOURCE_DIR} ${f})
    list(APPEND relative ${r})
  endforeach()
  list(SORT relative)
  list(JOIN relative "\n" text)
  file(CONFIGURE OUTPUT ${list_file} CONTENT "${text}\n")
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DLIST=${list_file} -DOUT=${header}
            -DSYMBOL=${symbol} -P ${VAPR_SOURCE_HASH_SCRIPT}
    DEPENDS ${ARGN} ${list_file} ${VAPR_SOURCE_HASH_SCRIPT}
    COMMENT "Hashing the ${name} sources"
    VERBATIM)
  add_custom_target(${target}_${name}_hash DEPENDS ${header})
  add_dependencies(${target} ${target}_${name}_hash)
  target_include_directories(${target} PRIVATE ${dir})
endfunction()
