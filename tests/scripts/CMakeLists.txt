# The GPU-side report scripts (scripts/gpu/*.py) on small hand-made inputs: they turn device
# results into committed reports, so a wrong count there would be a wrong figure.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME search_report_scripts
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/search_report_scripts_test.py
                   ${PROJECT_SOURCE_DIR}/scripts/gpu ${CMAKE_CURRENT_BINARY_DIR}/search_report_scripts_work)
  # The data scripts need numpy and PyYAML: scripts/setup's venv has them (every preset uses it
  # when it exists). They are always added, so a missing module fails them rather than hiding them.
  set(vapr_data_python ${Python3_EXECUTABLE})
  if(EXISTS ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python3)
    set(vapr_data_python ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python3)
  endif()
  # data/mbm/convert_raw_mbm.py rebuilds the committed mb_set.json from the raw MBM tarball.
  add_test(NAME mbm_converter
           COMMAND ${vapr_data_python} ${CMAKE_CURRENT_SOURCE_DIR}/mbm_converter_test.py
                   ${PROJECT_SOURCE_DIR}/data/mbm ${PROJECT_SOURCE_DIR}/data/robots/franka/franka_panda.urdf
                   ${CMAKE_CURRENT_BINARY_DIR}/mbm_converter_work)
  # scripts/perturb/perturb_mbm.py (perturbed MBM copies with independently proven goals) on a
  # few problems.
  add_test(NAME perturb_mbm
           COMMAND ${vapr_data_python} ${CMAKE_CURRENT_SOURCE_DIR}/perturb_mbm_test.py
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/perturb_mbm_work)
  set_tests_properties(perturb_mbm PROPERTIES TIMEOUT 120)
  # Report JSON against docs/schemas/ (committed outputs and fresh ones of the commands); the
  # venv has jsonschema.
  if(TARGET vapr)
    add_test(NAME json_schemas
             COMMAND ${vapr_data_python} ${CMAKE_CURRENT_SOURCE_DIR}/json_schemas_test.py ${PROJECT_SOURCE_DIR}
                     $<TARGET_FILE:vapr> ${CMAKE_CURRENT_BINARY_DIR}/json_schemas_work)
    set_tests_properties(json_schemas PROPERTIES TIMEOUT 300)
  endif()
endif()

# Every tracked C++/CUDA file follows .clang-format (one suite is enough: the check reads sources).
find_program(VAPR_CLANG_FORMAT NAMES clang-format clang-format-14)
if(VAPR_CLANG_FORMAT AND NOT VAPR_SANITIZE)
  add_test(NAME clang_format
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clang_format_test.sh ${VAPR_CLANG_FORMAT} ${PROJECT_SOURCE_DIR})
endif()
