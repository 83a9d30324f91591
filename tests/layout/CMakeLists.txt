# The layers of CMakeLists.txt, checked on every #include.
delassus_test(NAME layout.layers COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${CMAKE_SOURCE_DIR}
              LABELS unit)
