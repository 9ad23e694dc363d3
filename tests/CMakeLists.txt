# tests/ — unit (analytic), regression (golden outputs) and CLI tests, all through ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(unit_tests
  unit/test_contact_law.cpp
  unit/test_collisions.cpp
  unit/test_motion.cpp
  unit/test_neighbors.cpp
  unit/test_bond_law.cpp
  unit/test_golden_helper.cpp
  unit/test_fields.cpp
  unit/test_guards.cpp
  unit/test_compaction_analysis.cpp
  unit/test_time_step.cpp
  unit/test_exp.cpp
  unit/test_bonded_kernel.cpp
  unit/test_contact_kernel.cpp
  unit/test_optimizer.cpp
  unit/test_calibration.cpp
  unit/test_tablet_strength.cpp
  unit/test_contact_stress.cpp
  unit/test_comparison.cpp
)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(unit_tests PRIVATE tabletsim_core nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(unit_tests PROPERTIES LABELS unit ENVIRONMENT OMP_NUM_THREADS=1 DISCOVERY_TIMEOUT 60)

# Tests that run 2 OpenMP threads take both cores: ctest -j2 must not run two of them at once
# (busy-waiting threads on an oversubscribed machine slow a test down tenfold).
set(THREADED_TEST_PROPERTIES PROCESSORS 2 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
add_executable(threaded_tests unit/test_determinism.cpp)
target_link_libraries(threaded_tests PRIVATE tabletsim_core GTest::gtest_main)
target_include_directories(threaded_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# (TIMEOUT: a team whose threads wait for each other hangs where it should fail; the longest of
# these takes under a minute.)
gtest_discover_tests(threaded_tests PROPERTIES LABELS unit ${THREADED_TEST_PROPERTIES} TIMEOUT 300
                     DISCOVERY_TIMEOUT 60)

add_executable(regression_tests
  regression/test_fill.cpp
  regression/test_compaction.cpp
)
target_link_libraries(regression_tests PRIVATE tabletsim_core nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(regression_tests PRIVATE TABLETSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(regression_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# One thread: these beds lie below the team thresholds (kMinParticlesForTeam,
# EngineOptions::teamMinWork), so a second thread would only hold a core; that the thread count
# changes no bit is the determinism tests' to show. COST: the paper case takes ~75 s (see the end).
gtest_discover_tests(regression_tests PROPERTIES LABELS regression ENVIRONMENT OMP_NUM_THREADS=1
                     COST 60 DISCOVERY_TIMEOUT 60)

# Command-line behaviour: exit codes and messages (docs/cli.md).
if(TARGET tabletsim)
  set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh)
  set(CONFIGS ${CMAKE_CURRENT_SOURCE_DIR}/cli/configs)
  set(CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_runs)
  function(cli_test name rc text)
    add_test(NAME cli.${name} COMMAND ${EXPECT} ${rc} "${text}" -- $<TARGET_FILE:tabletsim> ${ARGN})
    set_tests_properties(cli.${name} PROPERTIES LABELS cli)
  endfunction()
  cli_test(unknown_key 2 "unknown key particles.cuont" check ${CONFIGS}/unknown_key.toml)
  cli_test(negative_radius 2 "free.particle[0].radius = -0.0004: expected a positive number" check ${CONFIGS}/negative_radius.toml)
  cli_test(narrow_die 2 "die.diameter = 0.0008 m is not wider than the largest particle (0.001 m)" check ${CONFIGS}/narrow_die.toml)
  cli_test(unplaceable 2 "could not place particle" run ${CONFIGS}/unplaceable.toml --out ${CLI_OUT}/unplaceable --overwrite --quiet)
  cli_test(every_problem_listed 2 "6 problems" check ${CONFIGS}/many_problems.toml)
  cli_test(ejection_without_cycle 2 "ejection.enabled = true with compression.unload = false: the tablet is ejected after the whole compaction cycle; set compression.enabled = true and compression.unload = true" check ${CONFIGS}/ejection_no_cycle.toml)
  cli_test(breaking_test_without_bonds 2 "breaking_test.enabled = true with bonds.enabled = false: without bonds the tablet has no strength to measure; set bonds.enabled = true" check ${CONFIGS}/breaking_no_bonds.toml)
  cli_test(bond_repulsion_with_paper_unloading 2 "bonds.repulsion = \"plastic\" with unloading = \"paper\": the paper variant's bonds unload through its B' switch; set unloading = \"plastic\"" check ${CONFIGS}/bond_repulsion_paper.toml)
  cli_test(after_break_strain_whole 2 "breaking_test.after_break_strain = 1: expected a value in [0, 1)" check ${CONFIGS}/after_break_whole.toml)
  cli_test(breaking_test_no_orientation 2 "breaking_test.orientations = 0: expected a value in [1, 180]" check ${CONFIGS}/breaking_no_orientation.toml)
  cli_test(bad_enum 2 "unloading = \"elastic\": expected one of \"paper\", \"plastic\"" check ${CONFIGS}/many_problems.toml)
  cli_test(bad_syntax 2 "bad_syntax.toml: line 1" check ${CONFIGS}/bad_syntax.toml)
  cli_test(missing_file 2 "no_such_file.csv\": cannot open the file" check ${CONFIGS}/missing_diameter_file.toml)
  cli_test(missing_config 2 "cannot open the config file" check ${CONFIGS}/does_not_exist.toml)
  cli_test(threads_too_many 2 "--threads 99999: expected a whole number from 1 to" run ${PROJECT_SOURCE_DIR}/examples/free/drop.toml --threads 99999 --out ${CLI_OUT}/threads --quiet)
  cli_test(threads_negative 2 "--threads -1: expected a whole number from 1 to" series ${CONFIGS}/tiny_series.toml --threads -1 --out ${CLI_OUT}/threads --quiet)
  cli_test(threads_key_too_many 2 "threads = 4096: expected 0 (every core) to" check ${CONFIGS}/too_many_threads.toml)
  cli_test(check_ok 0 "OK (die scenario, plastic unloading)" check ${PROJECT_SOURCE_DIR}/examples/paper/tablet.toml)
  # A non-empty output directory is never written into without --overwrite.
  add_test(NAME cli.nonempty_out_dir COMMAND bash -c
    "mkdir -p ${CLI_OUT}/keep && echo mine > ${CLI_OUT}/keep/notes.txt && ${EXPECT} 3 'not empty' -- $<TARGET_FILE:tabletsim> run ${PROJECT_SOURCE_DIR}/examples/free/drop.toml --out ${CLI_OUT}/keep --quiet && grep -q mine ${CLI_OUT}/keep/notes.txt")
  set_tests_properties(cli.nonempty_out_dir PROPERTIES LABELS cli)
endif()

if(TARGET tabletsim_io)
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
  find_package(HDF5 REQUIRED COMPONENTS C)
  add_executable(io_tests io/test_config_and_frames.cpp io/test_state_file.cpp io/test_die_outputs.cpp
    io/test_press_data.cpp)
  target_link_libraries(io_tests PRIVATE tabletsim_io VTK::CommonCore VTK::CommonDataModel VTK::IOXML hdf5::hdf5 GTest::gtest_main)
  target_include_directories(io_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(io_tests PRIVATE TABLETSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(io_tests PROPERTIES LABELS "unit;io" DISCOVERY_TIMEOUT 60)
endif()
if(TARGET tabletsim)
  cli_test(calibrate_bad_measured 2 "needs columns thickness_mm and max_force_kN" calibrate ${PROJECT_SOURCE_DIR}/examples/paper/tablet.toml --measured ${CONFIGS}/bad_measured.csv --out ${CLI_OUT}/cal --quiet)
  # A press curve the calibration cannot use: exit 2 naming the column, the line and a fix.
  set(CAL_CASE ${CONFIGS}/calibrate_truth.toml)
  cli_test(calibrate_curve_columns 2 "needs columns punch_position_mm and upper_force_kN (found: position, force)" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_no_columns.csv --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_curve_metres 2 "metres given as millimetres? Multiply the column by 1000" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_metres.csv --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_curve_sign 2 "column upper_force_kN: every force is ≤ 0 (-2.6 at line 42): compression is positive here; flip the column's sign" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_wrong_sign.csv --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_curve_non_monotone 2 "line 22: punch_position_mm rises from 4.0025 to 4.15 before the curve's smallest position (line 42)" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_non_monotone.csv --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_curve_short 2 "the curve never reaches the config's h_min: its smallest punch_position_mm is 3.3 (line 42), compression.min_separation is 2.9 mm; set [compression] min_separation = 0.0033" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_short.csv --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_fit_B_without_unloading 2 "calibrate --fit B: B is fixed by the unloading branch" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_loading_only.csv --fit k,B --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_fit_friction_without_lower 2 "give a --curve CSV with a lower_force_kN column" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_loading_only.csv --fit wall_friction --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_fit_K_b 2 "calibrate --fit K_b: the bond coefficient is fixed by breaking forces" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_loading_only.csv --fit k,K_b --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_fit_unknown 2 "calibrate --fit stiffness: not a constant calibration fits; expected a comma-separated list of k, a, A, B, wall_friction" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_loading_only.csv --fit stiffness --out ${CLI_OUT}/cal --quiet)
  cli_test(calibrate_two_data 2 "give either --curve CSV (force against punch position) or --measured CSV" calibrate ${CAL_CASE} --curve ${CONFIGS}/curve_loading_only.csv --measured ${CONFIGS}/bad_measured.csv --out ${CLI_OUT}/cal --quiet)
  # Known constants recovered from a curve tabletsim made (docs/calibration.md).
  add_test(NAME cli.calibrate_recovery COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/calibrate_recovery.sh
           $<TARGET_FILE:tabletsim> ${PROJECT_SOURCE_DIR} ${CLI_OUT}/calibrate_recovery)
  set_tests_properties(cli.calibrate_recovery PROPERTIES LABELS cli TIMEOUT 600)
  cli_test(series_without_table 2 "[series] needs seeds" series ${PROJECT_SOURCE_DIR}/examples/paper/tablet.toml --out ${CLI_OUT}/ser --quiet)
endif()
if(TARGET tabletsim)
  # The series end to end: fills, tablets, and a table row per thickness with mean ± sd.
  add_test(NAME cli.tiny_series COMMAND bash -c
    "$<TARGET_FILE:tabletsim> series ${CONFIGS}/tiny_series.toml --out ${CLI_OUT}/tiny_series --overwrite --quiet && grep -q '^| 1.90 | [0-9.]* ± ' ${CLI_OUT}/tiny_series/series_table.md && grep -q '^| 2.10 | [0-9.]* ± ' ${CLI_OUT}/tiny_series/series_table.md && test -f ${CLI_OUT}/tiny_series/seed2_h1.90mm/series.h5 && test -f ${CLI_OUT}/tiny_series/fill_seed1.h5 && test $(wc -l < ${CLI_OUT}/tiny_series/series_table.csv) -eq 3")
  set_tests_properties(cli.tiny_series PROPERTIES LABELS cli PROCESSORS 2)
endif()
# A series shared by MPI ranks: the one-process result byte for byte, also when stopped (SIGTERM
# to mpirun, a rank killed) and resumed (docs/cluster.md).
find_program(MPIRUN mpirun)
if(TARGET tabletsim AND TABLETSIM_WITH_MPI AND MPI_C_FOUND AND MPIRUN)
  # (stopping needs tablets longer than mpirun takes to pass a SIGTERM on; the stopped series
  # compare against one one-process run of theirs)
  set(LONG_REFERENCE ${CLI_OUT}/series_mpi_reference_long)
  add_test(NAME cli.series_mpi_reference_long COMMAND bash -c
    "rm -rf ${LONG_REFERENCE} && $<TARGET_FILE:tabletsim> series ${CONFIGS}/resume_series_long.toml --out ${LONG_REFERENCE} --quiet")
  set_tests_properties(cli.series_mpi_reference_long PROPERTIES LABELS cli PROCESSORS 2
    FIXTURES_SETUP series_long_reference)
  foreach(mode_config ranks:resume_series term:resume_series_long kill:resume_series_long
          calibrate:resume_series)
    string(REPLACE ":" ";" pair ${mode_config})
    list(GET pair 0 mode)
    list(GET pair 1 config)
    set(reference)
    if(config STREQUAL resume_series_long)
      set(reference ${LONG_REFERENCE})
    endif()
    add_test(NAME cli.series_mpi_${mode} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/series_mpi.sh
      $<TARGET_FILE:tabletsim> ${CONFIGS}/${config}.toml ${CLI_OUT}/series_mpi_${mode} ${mode} ${reference})
    set_tests_properties(cli.series_mpi_${mode} PROPERTIES LABELS cli PROCESSORS 2)
    if(reference)
      set_tests_properties(cli.series_mpi_${mode} PROPERTIES FIXTURES_REQUIRED series_long_reference)
    endif()
  endforeach()
  # One run on several ranks is refused, not run P times into one directory.
  add_test(NAME cli.mpi_run_refused COMMAND env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    ${EXPECT} 2 "only series and calibrate share their work among ranks" -- ${MPIRUN} --oversubscribe -n 2
    $<TARGET_FILE:tabletsim> run ${PROJECT_SOURCE_DIR}/examples/free/drop.toml --out ${CLI_OUT}/mpi_run --quiet)
  set_tests_properties(cli.mpi_run_refused PROPERTIES LABELS cli PROCESSORS 2)
endif()

# Rendering and the ParaView plugin (viz/, paraview_states/): offscreen pvbatch under Xvfb, on one
# small run made by the viz.run fixture. scripts/setup installs ParaView, Xvfb and ffmpeg.
find_program(PVBATCH pvbatch)
find_program(PVPYTHON pvpython)
find_program(XVFB_RUN xvfb-run)
find_program(FFPROBE ffprobe)
if(TARGET tabletsim AND PVBATCH AND PVPYTHON AND XVFB_RUN AND FFPROBE)
  set(VIZ_RUN ${CMAKE_CURRENT_BINARY_DIR}/viz_run)
  set(VIZ_OUT ${CMAKE_CURRENT_BINARY_DIR}/viz_figures)
  set(CHECK_PNG /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viz/check_png.py)
  add_test(NAME viz.run COMMAND $<TARGET_FILE:tabletsim> run ${CMAKE_CURRENT_SOURCE_DIR}/viz/small_die.toml --out ${VIZ_RUN} --overwrite --quiet)
  set_tests_properties(viz.run PROPERTIES FIXTURES_SETUP viz_run LABELS viz)
  add_test(NAME viz.plugin_reads_fields COMMAND env PYTHONPATH=${PROJECT_SOURCE_DIR}/viz/python
    ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/viz/test_plugin.py ${VIZ_RUN})
  # Every figure of a run; the stills show the spheres in their colour map (viridis), the bonds
  # in front of them (inferno) and the punches solid (their grey); the punch-pressure map is
  # drawn; the movie has one frame per particle frame of the run, its fill frames colour the
  # spheres by speed (cool-to-warm's blue of pellets at rest) and its inset marks the frame's
  # point (matplotlib's red).
  add_test(NAME viz.render_all COMMAND bash -c
    "rm -rf ${VIZ_OUT} && ${PROJECT_SOURCE_DIR}/viz/render_all ${VIZ_RUN} ${VIZ_OUT} --measured ${PROJECT_SOURCE_DIR}/examples/paper/table1_measured.csv \
     && ${CHECK_PNG} ${VIZ_OUT}/tablet_max_compression.png --colormap viridis \
     && ${CHECK_PNG} ${VIZ_OUT}/tablet_max_compression.png --colormap inferno --colormap-range 0.3,0.85 --min-colormap-fraction 0.01 --region 0.1,0.8 \
     && ${CHECK_PNG} ${VIZ_OUT}/tablet_max_compression.png --rgb 127,128,127 --min-rgb-fraction 0.03 \
     && ${CHECK_PNG} ${VIZ_OUT}/punch_pressure.png --colormap magma --min-colormap-fraction 0.02 \
     && ${CHECK_PNG} ${VIZ_OUT}/bonds_max_compression.png --min-fraction 0.002 \
     && ${CHECK_PNG} ${VIZ_OUT}/field_max_compression.png --min-fraction 0.1 \
     && ${CHECK_PNG} ${VIZ_OUT}/rh_map.png --min-fraction 0.1 \
     && ${CHECK_PNG} ${VIZ_OUT}/force_vs_position.png --min-fraction 0.01 \
     && ${CHECK_PNG} ${VIZ_OUT}/bonds_vs_force.png --min-fraction 0.01 \
     && test \"$(${FFPROBE} -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 ${VIZ_OUT}/movie.mp4)\" = \"$(grep -c '<DataSet' ${VIZ_RUN}/particles.pvd)\" \
     && ${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/viz/movie.py ${VIZ_RUN} ${VIZ_OUT}/kept.mp4 --keep-frames --every 4 \
     && ${CHECK_PNG} ${VIZ_OUT}/kept_frames/frame_00000.png --rgb 59,76,192 --min-rgb-fraction 0.0005 \
     && ${CHECK_PNG} $(ls ${VIZ_OUT}/kept_frames/inset_*.png | tail -1) --rgb 214,39,40 --min-rgb-fraction 0.0005")
  # The shipped state opens a run it was not made from (paths re-pointed) and renders it.
  add_test(NAME viz.state_opens_any_run COMMAND bash -c
    "${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/paraview_states/open_run.py ${VIZ_RUN} --png ${CMAKE_CURRENT_BINARY_DIR}/viz_state.png \
     && ${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/viz_state.png --min-fraction 0.1 --colormap viridis")
  set_tests_properties(viz.plugin_reads_fields viz.render_all viz.state_opens_any_run PROPERTIES
    FIXTURES_REQUIRED viz_run LABELS viz)
  # A whole cycle (max compression at 0.6 s, another die than the state's run) opened by the
  # shipped state offscreen and through the GUI's --script: at max compression, bonds in the tablet
  # view (inferno's reds, left of the colour bars), the field and map panels not blank, no warning.
  set(VIZ_FULL ${CMAKE_CURRENT_BINARY_DIR}/viz_full_cycle)
  add_test(NAME viz.run_full_cycle COMMAND $<TARGET_FILE:tabletsim> run ${CMAKE_CURRENT_SOURCE_DIR}/viz/full_cycle.toml --out ${VIZ_FULL} --overwrite --quiet)
  set_tests_properties(viz.run_full_cycle PROPERTIES FIXTURES_SETUP viz_full LABELS viz)
  set(PANEL_CHECKS
    "${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.png --colormap inferno --region 0,0.2 --colormap-range 0.45,0.85 --min-colormap-fraction 0.001 \
     && ${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.png --colormap inferno --region 0.34,0.67 --colormap-range 0.3,1 --min-colormap-fraction 0.05 \
     && ${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.png --colormap inferno --region 0.67,1 --colormap-range 0.2,1 --min-colormap-fraction 0.05")
  add_test(NAME viz.state_full_cycle COMMAND bash -c
    "${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/paraview_states/open_run.py ${VIZ_FULL} --png ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.png > ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.log 2>&1; rc=$?; cat ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.log; test $rc -eq 0 \
     && ! grep -q 'Could not determine array range' ${CMAKE_CURRENT_BINARY_DIR}/viz_full_state.log && ${PANEL_CHECKS}")
  add_test(NAME viz.state_gui_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viz/gui_open_run.sh
    ${PROJECT_SOURCE_DIR} ${VIZ_FULL} ${CMAKE_CURRENT_BINARY_DIR}/viz_gui)
  # The analysis arrays of the whole cycle at max compression: stresses against the punch forces,
  # punch pressure maps and rings against the punches' forces, the contact network against the
  # coordination and the walls' forces, bond overlap and load ratio, units in every file.
  add_test(NAME viz.analysis_arrays COMMAND /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/viz/check_analysis_arrays.py ${VIZ_FULL})
  # The fields of the whole cycle through the plugin: nothing outside the tablet, the solid
  # fraction against the relative density, each time step's image its own tablet's.
  add_test(NAME viz.plugin_reads_fields_full_cycle COMMAND env PYTHONPATH=${PROJECT_SOURCE_DIR}/viz/python
    ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/viz/test_plugin.py ${VIZ_FULL})
  set_tests_properties(viz.state_full_cycle viz.state_gui_script viz.analysis_arrays
    viz.plugin_reads_fields_full_cycle PROPERTIES
    FIXTURES_REQUIRED viz_full LABELS viz TIMEOUT 300)
else()
  message(WARNING "pvbatch, pvpython, xvfb-run or ffprobe not found: the rendering tests are "
                  "left out. scripts/setup installs them (paraview, python3-paraview, xvfb, ffmpeg).")
endif()

# Checkpoint and resume (docs/cli.md): SIGTERM and SIGKILL mid-compression, then resume; the
# result equals the uninterrupted run byte for byte. A damaged checkpoint is reported, not loaded.
if(TARGET tabletsim)
  foreach(mode term kill)
    add_test(NAME cli.interrupt_and_resume_${mode} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt_resume.sh
      $<TARGET_FILE:tabletsim> ${CONFIGS}/resume_case.toml ${CLI_OUT}/resume_${mode} ${mode})
    set_tests_properties(cli.interrupt_and_resume_${mode} PROPERTIES LABELS cli PROCESSORS 2)
  endforeach()
  add_test(NAME cli.truncated_checkpoint COMMAND bash -c
    "rm -rf ${CLI_OUT}/ckpt && $<TARGET_FILE:tabletsim> run ${CONFIGS}/resume_case.toml --out ${CLI_OUT}/ckpt --quiet --stop-after-step 100000; test $? -eq 5 && truncate -s $(($(stat -c %s ${CLI_OUT}/ckpt/checkpoint.h5) / 2)) ${CLI_OUT}/ckpt/checkpoint.h5 && ${EXPECT} 3 'checkpoint.h5' -- $<TARGET_FILE:tabletsim> resume ${CLI_OUT}/ckpt --quiet")
  add_test(NAME cli.resume_finished_run COMMAND bash -c
    "rm -rf ${CLI_OUT}/done && $<TARGET_FILE:tabletsim> run ${CONFIGS}/tiny_series.toml --out ${CLI_OUT}/done --quiet && ${EXPECT} 0 'already finished' -- $<TARGET_FILE:tabletsim> resume ${CLI_OUT}/done")
  cli_test(resume_not_a_run 2 "neither checkpoint.h5 nor config.resolved.toml" resume ${CONFIGS})
  set_tests_properties(cli.truncated_checkpoint cli.resume_finished_run PROPERTIES LABELS cli)
endif()

# A full disk (a small tmpfs in a private mount namespace) mid-compression: exit 3 naming the
# file, nothing half-written under a final name, and `resume` finishes once there is space; once
# with frames (a frame is the write that fails) and once without (a checkpoint is).
if(TARGET tabletsim)
  foreach(case_size disk_full_case:3100k disk_full_no_frames:300k)
    string(REPLACE ":" ";" pair ${case_size})
    list(GET pair 0 case)
    list(GET pair 1 size)
    add_test(NAME cli.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/disk_full.sh
      $<TARGET_FILE:tabletsim> ${CONFIGS}/${case}.toml ${CLI_OUT}/${case} ${size})
    set_tests_properties(cli.${case} PROPERTIES LABELS cli SKIP_RETURN_CODE 77)
  endforeach()
endif()

# Scripts that take the binary, the source tree and a work directory (tests/cli/*.sh):
#   run_directory  --overwrite removes only the files the manifest lists; one writer at a time (a
#                  lock naming the holder's pid); names and --out paths resolved before use;
#   free_scenario  stop and resume (SIGTERM, SIGHUP), setup checks, the output budget, the
#                  divergence guards;
#   check_sees     `check` refuses what `run` would only fail on later (time step, voxels, memory,
#                  a device as the diameter file, a name too long), `run` refuses it before writing;
#   breaking_test  ejection, relaxation and diametral tests: tables and summary agree, the relaxed
#                  tablet at rest, 1 and 2 threads and a resume give the same bytes, a platen too
#                  fast for a quasi-static test refused;
#   series_breaking a series with tests: its table's breaking force and σ_t are the mean ± sd of
#                  every test at a thickness, beside the measured breaking forces;
#   compare        two runs or series compared quantity by quantity: 1 and 2 threads agree, another
#                  seed does not, tolerance files decide per quantity, bad input exits 2.
if(TARGET tabletsim)
  foreach(script run_directory free_scenario check_sees breaking_test series_breaking compare)
    add_test(NAME cli.${script} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script}.sh
      $<TARGET_FILE:tabletsim> ${PROJECT_SOURCE_DIR} ${CLI_OUT}/${script})
    set_tests_properties(cli.${script} PROPERTIES LABELS cli)
  endforeach()
endif()

# A breaking test's still (viz/stills.py at the first test's end, as viz/render_all draws it): the
# tablet coloured by fragment (viridis' low end: one piece) between the two platens (solid grey
# discs).
if(TARGET tabletsim AND PVBATCH AND PVPYTHON AND XVFB_RUN AND FFPROBE)
  set_tests_properties(cli.breaking_test PROPERTIES FIXTURES_SETUP breaking_run)
  set(BREAK_FIGS ${CMAKE_CURRENT_BINARY_DIR}/breaking_figures)
  add_test(NAME viz.breaking_still COMMAND bash -c
    "rm -rf ${BREAK_FIGS} && ${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/viz/stills.py ${CLI_OUT}/breaking_test/one ${BREAK_FIGS} --event test_end \
     && ${CHECK_PNG} ${BREAK_FIGS}/tablet_test_end.png --colormap viridis --colormap-range 0,0.15 --min-colormap-fraction 0.05 \
     && ${CHECK_PNG} ${BREAK_FIGS}/tablet_test_end.png --rgb 117,118,117 --min-rgb-fraction 0.05")
  set_tests_properties(viz.breaking_still PROPERTIES FIXTURES_REQUIRED breaking_run LABELS viz)
  # The shipped breaking state opens the test's run at its break (open_run.py picks breaking.pvsm
  # at a test's event): the tablet by fragment (viridis) between its platens (their grey) in the
  # left view, the platen force curve (its red) in the chart, and no array-range warning; a run
  # without a test is refused at a test's event, naming breaking.csv.
  add_test(NAME viz.state_breaking COMMAND bash -c
    "${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/paraview_states/open_run.py ${CLI_OUT}/breaking_test/one --event broken --png ${BREAK_FIGS}_state.png > ${BREAK_FIGS}_state.log 2>&1; rc=$?; cat ${BREAK_FIGS}_state.log; test $rc -eq 0 \
     && ! grep -q 'Could not determine array range' ${BREAK_FIGS}_state.log \
     && ${CHECK_PNG} ${BREAK_FIGS}_state.png --region 0,0.56 --colormap viridis --colormap-range 0,0.15 --min-colormap-fraction 0.05 \
     && ${CHECK_PNG} ${BREAK_FIGS}_state.png --region 0,0.56 --rgb 117,118,117 --min-rgb-fraction 0.03 \
     && ${CHECK_PNG} ${BREAK_FIGS}_state.png --region 0.56,1 --rgb 214,38,41 --min-rgb-fraction 0.002 \
     && ! ${PROJECT_SOURCE_DIR}/viz/pvbatch ${PROJECT_SOURCE_DIR}/paraview_states/open_run.py ${VIZ_RUN} --event broken > ${BREAK_FIGS}_refused.log 2>&1 \
     && grep -q 'no breaking test (no breaking.csv)' ${BREAK_FIGS}_refused.log")
  set_tests_properties(viz.state_breaking PROPERTIES FIXTURES_REQUIRED "breaking_run;viz_run" LABELS viz)
endif()

# Guards and setup checks (docs/cli.md): a diverging run stops with exit 4 and keeps its frames;
# compression far below the bed's solid height is refused, near it only warned about.
if(TARGET tabletsim)
  add_test(NAME cli.diverged_run_stops COMMAND bash -c
    "${EXPECT} 4 'error: the run diverged: particles' -- $<TARGET_FILE:tabletsim> run ${CONFIGS}/diverges.toml --out ${CLI_OUT}/diverges --overwrite --quiet && grep -q 'overlap by' <($<TARGET_FILE:tabletsim> run ${CONFIGS}/diverges.toml --out ${CLI_OUT}/diverges --overwrite --quiet 2>&1) && test -s ${CLI_OUT}/diverges/particles.pvd && grep -q '\"status\": \"diverged\"' ${CLI_OUT}/diverges/summary.json && grep -q '\"error\": \"particles' ${CLI_OUT}/diverges/summary.json")
  cli_test(below_solid_height 2 "compression.min_separation = 0.002 m is 61.3497 % of the bed's expected solid height" check ${CONFIGS}/below_solid_height.toml)
  cli_test(near_solid_height_warns 0 "warning: compression: h_min = 1.5 mm is" run ${CONFIGS}/near_solid_height.toml --out ${CLI_OUT}/near_solid --overwrite --quiet)
  set_tests_properties(cli.diverged_run_stops PROPERTIES LABELS cli)
endif()

# The config loader, the diameter CSV and the checkpoint reader under libFuzzer + ASan + UBSan
# (tests/fuzz/run_fuzz.sh builds them with clang in build-fuzz/ where scripts/test has not yet;
# scripts/setup installs clang and libclang-rt-14-dev); the checkpoint fuzzer starts from a small
# run's checkpoint and fill. A longer run over 10^5 inputs each: bench/fuzz_readers.sh.
find_program(CLANGXX clang++)
if(CLANGXX AND TARGET tabletsim)
  add_test(NAME fuzz.config_loader COMMAND ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzz.sh config 60)
  add_test(NAME fuzz.diameter_csv COMMAND ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzz.sh diameters 20)
  add_test(NAME fuzz.checkpoint_reader COMMAND bash -c
    "$<TARGET_FILE:tabletsim> run ${CONFIGS}/tiny_series.toml --out ${CLI_OUT}/fuzz_seed --overwrite --quiet 2>/dev/null && ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzz.sh checkpoint 20 ${CLI_OUT}/fuzz_seed/checkpoint.h5 ${CLI_OUT}/fuzz_seed/fill_state.h5")
  # (one at a time: they share build-fuzz/)
  set_tests_properties(fuzz.config_loader fuzz.diameter_csv fuzz.checkpoint_reader PROPERTIES
    LABELS fuzz TIMEOUT 600 RESOURCE_LOCK build_fuzz)
else()
  message(WARNING "clang++ not found: the fuzz tests are left out (scripts/setup installs clang).")
endif()

# `tabletsim report` on the viz run, rendered by a real browser (headless Chromium, installed by
# scripts/setup): five embedded figures, a non-blank page, and the plots' lines and bars drawn
# (matplotlib's C0 blue, the histogram's red).
find_program(CHROMIUM chromium)
if(TARGET tabletsim AND CHROMIUM AND PVBATCH)
  add_test(NAME report.renders_in_chromium COMMAND bash -c
    "$<TARGET_FILE:tabletsim> report ${VIZ_RUN} && test $(grep -o 'data:image/png;base64' ${VIZ_RUN}/report.html | wc -l) -eq 5 \
     && grep -q 'Heckel yield pressure' ${VIZ_RUN}/report.md \
     && ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars --screenshot=${CMAKE_CURRENT_BINARY_DIR}/report.png --window-size=1200,4000 file://${VIZ_RUN}/report.html \
     && ${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/report.png --min-fraction 0.05 --rgb 31,119,180 \
     && ${CHECK_PNG} ${CMAKE_CURRENT_BINARY_DIR}/report.png --min-fraction 0.05 --rgb 181,72,42 --min-rgb-fraction 0.005")
  set_tests_properties(report.renders_in_chromium PROPERTIES FIXTURES_REQUIRED viz_run LABELS "viz;report")
endif()
if(TARGET tabletsim AND PVBATCH)
  # A user's press curve (columns punch_position_mm, force_kN; this one is synthetic) shown against
  # the simulation: a sixth figure. A file without those columns is refused with their names.
  add_test(NAME report.measured_press_curve COMMAND bash -c
    "$<TARGET_FILE:tabletsim> report ${VIZ_RUN} --measured-curve ${CMAKE_CURRENT_SOURCE_DIR}/viz/press_curve_example.csv && test $(grep -o 'data:image/png;base64' ${VIZ_RUN}/report.html | wc -l) -eq 6 && test -s ${VIZ_RUN}/figures/press_curve.png \
     && { ! $<TARGET_FILE:tabletsim> report ${VIZ_RUN} --measured-curve ${CMAKE_CURRENT_SOURCE_DIR}/cli/configs/bad_measured.csv 2> ${CMAKE_CURRENT_BINARY_DIR}/bad_curve.log; } && grep -q 'needs columns punch_position_mm and upper_force_kN (or force_kN)' ${CMAKE_CURRENT_BINARY_DIR}/bad_curve.log")
  set_tests_properties(report.measured_press_curve PROPERTIES FIXTURES_REQUIRED viz_run LABELS "viz;report"
    DEPENDS report.renders_in_chromium)
endif()
if(TARGET tabletsim)
  # Periodic checkpoints (every 0.3 s here) must not disturb the wall-time bookkeeping: the
  # compaction's wall time stays below the whole run's.
  add_test(NAME cli.checkpoints_keep_wall_time COMMAND bash -c
    "$<TARGET_FILE:tabletsim> run ${CONFIGS}/resume_case.toml --out ${CLI_OUT}/walltime --overwrite --quiet && /usr/bin/python3 -c \"import json,sys; s=json.load(open('${CLI_OUT}/walltime/summary.json')); print(s['compression_wall_time_s'], s['wall_time_s']); sys.exit(0 if 0 < s['compression_wall_time_s'] < s['wall_time_s'] else 1)\"")
  set_tests_properties(cli.checkpoints_keep_wall_time PROPERTIES LABELS cli)
endif()

# ctest -j starts tests in descending COST. A fresh build has no measured costs (ctest keeps them
# in Testing/Temporary), so the long tests give theirs, in seconds on a 2-core machine, and the
# setup of a fixture the time of the tests behind it as well: started first, they do not end the
# suite running alone on one core.
foreach(test_cost cli.calibrate_recovery:100 cli.breaking_test:110 viz.render_all:80
        fuzz.config_loader:65 viz.run_full_cycle:65 viz.run:60 fuzz.checkpoint_reader:30
        fuzz.diameter_csv:21 viz.state_gui_script:25 viz.state_full_cycle:25
        viz.breaking_still:21 viz.state_opens_any_run:21 cli.compare:16 cli.run_directory:16)
  string(REPLACE ":" ";" pair ${test_cost})
  list(GET pair 0 test)
  list(GET pair 1 cost)
  if(TEST ${test})
    set_tests_properties(${test} PROPERTIES COST ${cost})
  endif()
endforeach()
