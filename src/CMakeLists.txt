# src/ — tabletsim_core (physics, engine, scenarios, analysis: Eigen + OpenMP; NLopt for calibration),
# tabletsim_io (config, VTK, HDF5, JSON, CSV) and the tabletsim command line.
add_library(tabletsim_core STATIC
  model/contact_law.cpp
  engine/team.cpp
  engine/resolve_model.cpp
  engine/neighbor_list.cpp
  engine/wall_list.cpp
  engine/force_pass.cpp
  engine/force_pass_pairs.cpp
  engine/force_pass_particles.cpp
  engine/integrator.cpp
  engine/kernels/kernel_table.cpp
  engine/kernels/kernels_generic.cpp
  engine/kernels/kernels_avx2.cpp
  engine/kernels/kernels_avx512.cpp
  engine/guards.cpp
  engine/contact_network.cpp
  scenario/run_config.cpp
  scenario/config_keys.cpp
  scenario/build.cpp
  scenario/die.cpp
  scenario/after_cycle.cpp
  scenario/free_run.cpp
  scenario/run_guard.cpp
  scenario/calibration.cpp
  scenario/optimizer.cpp
  scenario/parallel_runner.cpp
  analysis/bed_metrics.cpp
  analysis/fields.cpp
  analysis/compaction.cpp
  analysis/tablet_strength.cpp
  analysis/contact_stress.cpp
  analysis/punch_pressure.cpp
  analysis/comparison.cpp
)
target_include_directories(tabletsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tabletsim_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE NLopt::nlopt)
target_compile_options(tabletsim_core PRIVATE ${TABLETSIM_WARNINGS})
# The kernels: selects may evaluate both sides (no traps), no fused multiply-adds (the same bits
# in every variant: a fused multiply-add only where the source calls std::fma); the AVX2 and
# AVX-512 variants may gather.
set_source_files_properties(engine/kernels/kernels_generic.cpp engine/kernels/kernels_avx2.cpp
  engine/kernels/kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno;-ffp-contract=off;-fopenmp-simd")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_property(SOURCE engine/kernels/kernels_avx2.cpp APPEND PROPERTY
    COMPILE_OPTIONS "-mavx2;-mfma;-mtune-ctrl=use_gather_4parts")
  set_property(SOURCE engine/kernels/kernels_avx512.cpp APPEND PROPERTY
    COMPILE_OPTIONS "-mavx512f;-mprefer-vector-width=512;-mtune=skylake-avx512")
endif()

if(TABLETSIM_WITH_IO)
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(ZLIB REQUIRED)  # (CRC-32 of the HDF5 files' headers)
  # OpenVDB 10 ships only a Find module, in its own folder.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(OpenVDB REQUIRED)

  add_library(tabletsim_io STATIC
    io/config.cpp
    io/vtk_writer.cpp
    io/run_directory.cpp
    io/output_file.cpp
    io/h5_memory_file.cpp
    io/csv.cpp
    io/series_writer.cpp
    io/state_file.cpp
    io/field_writer.cpp
    io/vdb_file.cpp
    io/checkpoint.cpp
    io/summary.cpp
    io/series_table.cpp
    io/tables.cpp
    io/run_comparison.cpp
    io/after_cycle_tables.cpp
    io/press_data.cpp
  )
  target_include_directories(tabletsim_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(tabletsim_io
    PUBLIC tabletsim_core nlohmann_json::nlohmann_json
    PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML hdf5::hdf5 tomlplusplus::tomlplusplus
            OpenVDB::openvdb ZLIB::ZLIB)
  target_compile_options(tabletsim_io PRIVATE ${TABLETSIM_WARNINGS})

  add_executable(tabletsim app/main.cpp app/commands.cpp app/compare_command.cpp app/run_command.cpp app/die_run.cpp app/free_case.cpp
    app/series_command.cpp app/calibrate_command.cpp app/progress_line.cpp app/stop_signal.cpp
    app/ranks.cpp)
  target_link_libraries(tabletsim PRIVATE tabletsim_io CLI11::CLI11)
  # MPI, when found: `mpirun -n P tabletsim series|calibrate` shares a study's tablets among ranks.
  if(TABLETSIM_WITH_MPI AND MPI_C_FOUND)
    target_link_libraries(tabletsim PRIVATE MPI::MPI_C)
    # (the C interface only: no deprecated C++ bindings to link)
    target_compile_definitions(tabletsim PRIVATE TABLETSIM_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  endif()
  # `tabletsim report` runs the repository's viz/report.py.
  target_compile_definitions(tabletsim PRIVATE TABLETSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(tabletsim PRIVATE ${TABLETSIM_WARNINGS})
endif()
