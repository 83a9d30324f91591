# The layers of CMakeLists.txt, checked on every #include.
delassus_test(NAME layout.layers COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${CMAKE_SOURCE_DIR}
              LABELS unit)
# The four labels partition the suite (ctest's own listing, discovered GoogleTest cases included).
delassus_test(NAME layout.labels
              COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_labels.py --ctest ${CMAKE_CTEST_COMMAND}
                      --build ${CMAKE_BINARY_DIR}
              LABELS unit TIMEOUT 600)
