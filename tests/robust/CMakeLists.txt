# Robustness (issue 12): every bad input answered by one line (the table in bad_input_table.py
# is the list), damaged FCLIB files refused before libfclib reads them (valgrind-clean), and the
# crash campaign (SIGKILL at five points, restart bit-identical; damaged and missing slots).
set(robust_dir ${CMAKE_CURRENT_SOURCE_DIR})
delassus_test(NAME robust.bad-input COMMAND ${DELASSUS_PYTHON} ${robust_dir}/bad_input_table.py
              LABELS system TIMEOUT 300)
delassus_test(NAME robust.fclib-valgrind COMMAND ${DELASSUS_PYTHON} ${robust_dir}/bad_input_table.py --valgrind
              LABELS system TIMEOUT 300)
delassus_test(NAME robust.crash-campaign COMMAND ${DELASSUS_PYTHON} ${robust_dir}/crash_campaign.py
              LABELS system TIMEOUT 300)
delassus_test(NAME robust.disk-full COMMAND ${DELASSUS_PYTHON} ${robust_dir}/disk_full.py LABELS system TIMEOUT 120)
