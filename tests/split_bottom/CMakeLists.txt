# The split-bottom cell on a tiny system (tests/split_bottom/tiny.yaml, ~190 grains): unit tests
# of the field accumulator and checkpoint format, then a preparation run whose checkpoint the
# shear, gravity and restart tests continue from (CTest fixture sb_prepared).
delassus_gtest(test_split_bottom test_fields_checkpoint.cpp test_cell.cpp)

set(sb_dir ${CMAKE_CURRENT_SOURCE_DIR})
delassus_test(NAME split_bottom.prepare COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_prepare.py
              LABELS system TIMEOUT 300)
set_tests_properties(split_bottom.prepare PROPERTIES FIXTURES_SETUP sb_prepared)
foreach(t shear gravity restart shadow)
  delassus_test(NAME split_bottom.${t} COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_${t}.py
                LABELS system TIMEOUT 300)
  set_tests_properties(split_bottom.${t} PROPERTIES FIXTURES_REQUIRED sb_prepared)
endforeach()
set_tests_properties(split_bottom.shear PROPERTIES FIXTURES_SETUP sb_sheared)
# tools/fc-dump-shear: two real shear steps of the tiny cell as FCLIB files (the solver matrix's
# rows read two such steps kept in tests/solvers/shear-steps/).
delassus_test(NAME split_bottom.fc_dump COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_fc_dump.py LABELS system TIMEOUT 300)
set_tests_properties(split_bottom.fc_dump PROPERTIES FIXTURES_REQUIRED sb_prepared)
# tools/sb-analyze on the sheared cell (a real run, beside tests/analysis' synthetic files).
delassus_test(NAME split_bottom.analyze COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_analyze.py
              LABELS system TIMEOUT 240)
set_tests_properties(split_bottom.analyze PROPERTIES FIXTURES_REQUIRED sb_sheared)
# bench/lammps/split_bottom.in (bench-shear's LAMMPS peer) on the tiny cell; skipped without lmp.
delassus_test(NAME split_bottom.lammps COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_lammps.py LABELS system TIMEOUT 240)
set_tests_properties(split_bottom.lammps PROPERTIES FIXTURES_REQUIRED "sb_prepared;sb_sheared")
# The provenance records of the sheared cell (two runs: preparation, shear), read by h5dump -a.
delassus_test(NAME split_bottom.provenance COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_provenance.py
              LABELS system TIMEOUT 120)
set_tests_properties(split_bottom.provenance PROPERTIES FIXTURES_REQUIRED sb_sheared)
# tools/sb-reproduce: every run of every set starts (one step each, from a fresh cell).
delassus_test(NAME split_bottom.reproduce COMMAND ${DELASSUS_PYTHON} ${sb_dir}/sb_reproduce.py LABELS system TIMEOUT 600)
