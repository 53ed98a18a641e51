# The tests across modules: the wsplat application's contract and DRR workflow, the Python
# package, the examples, the readers under ASan, the benchmarks' runs, MPI, the installed package
# and the ParaView plugin. The unit and mapper tests sit beside their modules (Filters/Testing,
# Rendering/Testing, IO/Testing).
# The wsplat command-line contract (help, errors, JSON keys, files, geometry conventions).
set(_wsplat_have_openvdb 0)
if(TARGET WaveletSplat::IOOpenVDB)
  set(_wsplat_have_openvdb 1)
endif()
add_test(NAME CLI.contract COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/cli/test_wsplat.sh" $<TARGET_FILE:wsplat>)
set_tests_properties(CLI.contract PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "WSPLAT_HAVE_OPENVDB=${_wsplat_have_openvdb}")

# The DRR workflow (issue 27): Hounsfield units against a closed form, output files by extension.
foreach(_drr hounsfield outputs poses pyramid_file device bench_volume)
  add_test(NAME CLI.drr_${_drr} COMMAND bash -c "d=$(mktemp -d) && /usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/cli/drr_${_drr}.py' '$<TARGET_FILE:wsplat>' \"$d\"; rc=$?; rm -rf \"$d\"; exit $rc")
  set_tests_properties(CLI.drr_${_drr} PROPERTIES LABELS cli TIMEOUT 300 PASS_REGULAR_EXPRESSION "checks passed")
endforeach()

# An RTK geometry file written by itk-rtk (issue 39): --rtk-geometry against the closed form from
# RTK's own matrices and against RTK's Joseph projector. Needs itk-rtk (scripts/setup-peers.sh, or
# WSPLAT_RTK_PYTHON naming a Python that has it); reported as skipped without it.
add_test(NAME Peers.rtk_geometry COMMAND bash -c "py=\"\${WSPLAT_RTK_PYTHON:-${CMAKE_SOURCE_DIR}/.venv-peers/bin/python}\"; \
  \"$py\" -c 'from itk import RTK' >/dev/null 2>&1 || { echo 'skipped: no Python with itk-rtk (scripts/setup-peers.sh)'; exit 77; }; \
  d=$(mktemp -d) && \"$py\" '${CMAKE_SOURCE_DIR}/bench/drr/rtk_geometry_check.py' '$<TARGET_FILE:wsplat>' \"$d\" --check; rc=$?; rm -rf \"$d\"; exit $rc")
set_tests_properties(Peers.rtk_geometry PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77)

# Interactive viewer and Figure 2 (need X: run under Xvfb like the regression tests).
add_test(NAME CLI.view_snapshot COMMAND /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Testing/cli/check_snapshot.py"
  $<TARGET_FILE:wsplat> "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(CLI.view_snapshot PROPERTIES LABELS rendering TIMEOUT 120 PASS_REGULAR_EXPRESSION "1 passed")
# Figure 2: the exit code, the PNG, and its 1D curves against a brute-force least-squares projection.
add_test(NAME CLI.figure2 COMMAND bash -c "d=$(mktemp -d) && /usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/cli/check_figure2.py' '$<TARGET_FILE:wsplat>' \"$d\"; rc=$?; rm -rf \"$d\"; exit $rc")
set_tests_properties(CLI.figure2 PROPERTIES LABELS rendering TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 passed, 0 failed")

# README command 1's main job (issue 44): the MNI template and the phantom, the figure and the table.
add_test(NAME CLI.demo COMMAND bash -c "d=$(mktemp -d) && '$<TARGET_FILE:wsplat>' demo --output \"$d/mni\" && \
/usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/cli/demo_check.py' \"$d/mni\" && \
'$<TARGET_FILE:wsplat>' demo --size 64 --screen 256 --output \"$d/phantom\" && \
/usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/cli/demo_check.py' \"$d/phantom\" closed-form; rc=$?; rm -rf \"$d\"; exit $rc")
set_tests_properties(CLI.demo PROPERTIES LABELS cli TIMEOUT 300)

# The Python example, with Debian's /usr/bin/python3 and the build's waveletsplat package.
if(WSPLAT_PYTHON_PATH)
  add_test(NAME Python.xray_gaussian COMMAND /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Examples/Python/xray_gaussian.py")
  set_tests_properties(Python.xray_gaussian PROPERTIES LABELS "rendering;python" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}")
  # The NumPy X-ray without a display (waveletsplat.xray, Pyramid) against `wsplat render`.
  add_test(NAME Python.numpy_xray COMMAND bash -c "d=$(mktemp -d) && env -u DISPLAY /usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/Python/test_xray.py' '$<TARGET_FILE:wsplat>' \"$d\"; rc=$?; rm -rf \"$d\"; exit $rc")
  set_tests_properties(Python.numpy_xray PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}" PASS_REGULAR_EXPRESSION "xray checks passed")
  # Its exact adjoint (waveletsplat.xray_adjoint): the dot-product identity and a closed form.
  add_test(NAME Python.xray_adjoint COMMAND env -u DISPLAY /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Testing/Python/test_xray_adjoint.py")
  set_tests_properties(Python.xray_adjoint PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}" PASS_REGULAR_EXPRESSION "xray_adjoint checks passed")
  # Real devices' geometry from Python (issue 39): xray and its adjoint against the closed form.
  add_test(NAME Python.xray_device COMMAND env -u DISPLAY /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Testing/Python/test_xray_device.py")
  set_tests_properties(Python.xray_device PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}" PASS_REGULAR_EXPRESSION "xray device checks passed")
  # The Additive and AverageIntensity screens against vtkGPUVolumeRayCastMapper and closed forms,
  # SelectScalarArray and VectorMode (issue 43); under Xvfb.
  add_test(NAME Python.blend_modes COMMAND /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Testing/Python/test_blend_modes.py"
    "${CMAKE_SOURCE_DIR}")
  set_tests_properties(Python.blend_modes PROPERTIES LABELS "rendering;python" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}" PASS_REGULAR_EXPRESSION "1 passed, 0 failed")
  # Iterative reconstruction (CGLS) from closed-form projections with xray and xray_adjoint_sum.
  add_test(NAME Python.reconstruct_cgls COMMAND env -u DISPLAY /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Examples/Python/reconstruct_cgls.py" --check)
  set_tests_properties(Python.reconstruct_cgls PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${WSPLAT_PYTHON_PATH}" PASS_REGULAR_EXPRESSION "CGLS checks passed")
elseif(NOT WSPLAT_WRAP_PYTHON)
  wsplat_skipped_test(Python.xray_gaussian "built with WSPLAT_WRAP_PYTHON=OFF")
  wsplat_skipped_test(Python.numpy_xray "built with WSPLAT_WRAP_PYTHON=OFF")
  wsplat_skipped_test(Python.xray_adjoint "built with WSPLAT_WRAP_PYTHON=OFF")
  wsplat_skipped_test(Python.reconstruct_cgls "built with WSPLAT_WRAP_PYTHON=OFF")
  wsplat_skipped_test(Python.xray_device "built with WSPLAT_WRAP_PYTHON=OFF")
  wsplat_skipped_test(Python.blend_modes "built with WSPLAT_WRAP_PYTHON=OFF")
else()
  wsplat_skipped_test(Python.xray_gaussian "VTK's Python wrapping was not found")
  wsplat_skipped_test(Python.numpy_xray "VTK's Python wrapping was not found")
  wsplat_skipped_test(Python.xray_adjoint "VTK's Python wrapping was not found")
  wsplat_skipped_test(Python.reconstruct_cgls "VTK's Python wrapping was not found")
  wsplat_skipped_test(Python.xray_device "VTK's Python wrapping was not found")
  wsplat_skipped_test(Python.blend_modes "VTK's Python wrapping was not found")
endif()

add_test(NAME Example.SwapMapper COMMAND SwapMapper
  -V "${CMAKE_SOURCE_DIR}/Testing/Data/Baseline/SwapMapper.png" -T "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(Example.SwapMapper PROPERTIES LABELS rendering TIMEOUT 300)

if(TARGET WaveletSplat::IOOpenVDB)
  set(_vdb "${CMAKE_BINARY_DIR}/Testing/Temporary/cloud.vdb")
  set(_out "${CMAKE_BINARY_DIR}/Testing/Temporary/cloud")
  add_test(NAME CLI.sparse_vdb COMMAND bash -c "'$<TARGET_FILE:MakeTestVDB>' '${_vdb}' --blobs 3 --box 300 && \
'$<TARGET_FILE:wsplat>' render '${_vdb}' --size 96 --direction 0.3,0.5,0.8 --output '${_out}_dense.vti' && \
'$<TARGET_FILE:wsplat>' render '${_vdb}' --sparse --json --size 96 --direction 0.3,0.5,0.8 --output '${_out}_sparse.vti' > '${_out}.json' && \
/usr/bin/python3 -c \"import json; d=json.load(open('${_out}.json')); s=d['sparse']; assert s['voxels'] < 0.1 * s['box_voxels'], s; print(s)\" && \
/usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/compare_vti.py' '${_out}_dense.vti' '${_out}_sparse.vti' 1e-5 && echo '1 passed'")
  set_tests_properties(CLI.sparse_vdb PROPERTIES LABELS "cli;io" TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 passed")
  # Sparse levels (issue 24): --sparse --level J (bricks reduced on the unbounded lattice) equals
  # the dense path's level J of the same samples, zero-padded so far (200 voxels) that the dense
  # domain's faces do not reach them and aligned so that both levels share their nodes (the box
  # starts at a multiple of 8). No skip, so that both splat every coefficient. The level's
  # truncation error (Pythagoras on the bricks' energies) equals the dense pyramid's (its details),
  # and --level auto picks the coarsest level whose truncation error meets the budget
  # (truncation 0.0046, 0.166, 0.652 at levels 1-3 here).
  set(_lvl "${CMAKE_BINARY_DIR}/Testing/Temporary/sparse_levels")
  add_test(NAME CLI.sparse_levels COMMAND bash -c "set -e; '$<TARGET_FILE:MakeTestVDB>' '${_lvl}.vdb' --blobs 2 --box 64 \
--dense '${_lvl}_dense.mha' --pad 200 --align 8; \
for opt in '--pixel 0.4 --level 1' '--pixel 0.4 --level 2' '--pixel 0.4 --level 3' \
  '--level 2 --camera-distance 400 --view-angle 4 --degree 5'; do \
'$<TARGET_FILE:wsplat>' render '${_lvl}.vdb' --sparse --size 64 --direction 0.3,0.5,0.8 --skip-fraction 0 $opt \
--json --output '${_lvl}_sparse.vti' > '${_lvl}.json'; \
/usr/bin/python3 -c \"import json; d=json.load(open('${_lvl}.json')); s=d['sparse']; assert len(s['levels']) == d['level'] + 1, s; print(s['levels'])\"; \
'$<TARGET_FILE:wsplat>' render '${_lvl}_dense.mha' --size 64 --direction 0.3,0.5,0.8 --skip-fraction 0 $opt \
--json --output '${_lvl}_dense.vti' > '${_lvl}_dense.json'; \
/usr/bin/python3 -c \"import json; s=json.load(open('${_lvl}.json'))['truncation_error']; \
d=json.load(open('${_lvl}_dense.json'))['truncation_error']; print('truncation: sparse', s, 'dense', d); \
assert d > 1e-3 and abs(s - d) <= 1e-5 + 1e-4 * d\"; \
/usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/compare_vti.py' '${_lvl}_dense.vti' '${_lvl}_sparse.vti' 1e-5; done; \
rm -f '${_lvl}_dense.mha'; \
for b in '0.01 1' '0.2 2' '0.7 3'; do set -- $b; \
'$<TARGET_FILE:wsplat>' render '${_lvl}.vdb' --sparse --size 64 --direction 0.3,0.5,0.8 --level auto --error-budget $1 \
--json --output '${_lvl}_sparse.vti' > '${_lvl}.json'; \
/usr/bin/python3 -c \"import json; d=json.load(open('${_lvl}.json')); print('budget', $1, 'level', d['level'], d['truncation_error']); \
assert d['level'] == $2 and d['truncation_error'] <= $1 and 'budget_met' in d, d\"; done; echo '1 passed'")
  set_tests_properties(CLI.sparse_levels PROPERTIES LABELS "cli;io" TIMEOUT 600 PASS_REGULAR_EXPRESSION "1 passed")
else()
  wsplat_skipped_test(OpenVDBReader "built with WSPLAT_OPENVDB=OFF")
  wsplat_skipped_test(CLI.sparse_vdb "built with WSPLAT_OPENVDB=OFF")
  wsplat_skipped_test(CLI.sparse_levels "built with WSPLAT_OPENVDB=OFF")
endif()

# The CLI's volume input under ASan+UBSan (this target only; VTK itself is not instrumented): a
# few hundred mutated headers and truncations per format, read in one process (Testing/cli).
find_package(ZLIB REQUIRED)
set(_wsplat_app "${CMAKE_SOURCE_DIR}/Applications/wsplat")
add_executable(FuzzReaders "${CMAKE_SOURCE_DIR}/Testing/cli/FuzzReaders.cxx" "${_wsplat_app}/wsplatIO.cxx"
  "${_wsplat_app}/wsplatIODicom.cxx" "${_wsplat_app}/wsplatFileCheck.cxx" "${_wsplat_app}/wsplatFileCheckText.cxx"
  "${_wsplat_app}/wsplatFileCheckBinary.cxx" "${_wsplat_app}/wsplatVtkLog.cxx")
target_include_directories(FuzzReaders PRIVATE "${_wsplat_app}")
target_compile_options(FuzzReaders PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
target_link_options(FuzzReaders PRIVATE -fsanitize=address,undefined)
target_link_libraries(FuzzReaders PRIVATE WaveletSplat::WaveletSplat glm::glm VTK::CommonCore VTK::CommonDataModel
  VTK::CommonExecutionModel VTK::CommonMath VTK::IOImage VTK::IOXML VTK::ImagingCore ZLIB::ZLIB)
set(_fuzz_vdb none)
if(TARGET WaveletSplat::IOOpenVDB)
  target_link_libraries(FuzzReaders PRIVATE WaveletSplat::IOOpenVDB)
  target_compile_definitions(FuzzReaders PRIVATE WSPLAT_HAVE_OPENVDB=1)
  set(_fuzz_vdb $<TARGET_FILE:MakeTestVDB>)
endif()
add_test(NAME CLI.fuzz_readers COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/cli/fuzz_readers.sh" $<TARGET_FILE:FuzzReaders>
  ${_fuzz_vdb} 200)
set_tests_properties(CLI.fuzz_readers PROPERTIES LABELS "cli;io" TIMEOUT 1500
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:allocator_may_return_null=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# The benchmark runs (a few configurations) and its CSV holds sane errors for our rows and
# reslice B-spline against the closed form.
add_test(NAME CLI.bench_quick COMMAND bash -c "'$<TARGET_FILE:wsplat>' bench --quick --size 48 --screen 64 --repeats 1 --output '${CMAKE_BINARY_DIR}/Testing/Temporary/bench' > /dev/null && /usr/bin/python3 -c \"import csv,sys; rows=list(csv.DictReader(open('${CMAKE_BINARY_DIR}/Testing/Temporary/bench/bench.csv'))); m2=[float(r['rel_l2_error']) for r in rows if 'Method 2' in r['method'] and r['level']=='0']; bs=[float(r['rel_l2_error']) for r in rows if 'B-spline' in r['method']]; assert m2 and bs and max(m2)<1e-3 and max(bs)<1e-3, (m2, bs); print('1 passed, 0 failed')\"")
set_tests_properties(CLI.bench_quick PROPERTIES LABELS rendering TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 passed")
# The rotating-camera scene: one row per level and the GPU mapper's row; our last frame against the
# closed form of the blobs (the camera turned 5 x 7.5 degrees).
add_test(NAME CLI.bench_rotate COMMAND bash -c "'$<TARGET_FILE:wsplat>' bench --rotate --size 64 --levels 0,1 --frames 3 --screen 128 --output '${CMAKE_BINARY_DIR}/Testing/Temporary/rotate' > /dev/null && /usr/bin/python3 -c \"import csv; rows=list(csv.DictReader(open('${CMAKE_BINARY_DIR}/Testing/Temporary/rotate/rotate.csv'))); ours=[r for r in rows if r['level'] in ('0','1')]; gpu=[r for r in rows if 'GPU' in r['method']]; assert len(ours)==2 and len(gpu)==1, rows; assert all(float(r['frames_per_s'])>0 and float(r['mapper_frame_s'])>0 for r in ours), ours; e=[float(r['rel_l2_error']) for r in ours]; assert e[0]<2e-4 and e[0]<e[1]<2e-2, e; print('1 passed, 0 failed')\"")
set_tests_properties(CLI.bench_rotate PROPERTIES LABELS rendering TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 passed")
# VTK's default camera (issue 23): one perspective and one ParallelProjectionOn row per level, the
# perspective frame as accurate as the parallel one against the closed form of its own rays.
add_test(NAME CLI.bench_rotate_vtk_camera COMMAND bash -c "'$<TARGET_FILE:wsplat>' bench --rotate --vtk-camera --size 48 --levels 0 --frames 2 --no-gpu --screen 128 --output '${CMAKE_BINARY_DIR}/Testing/Temporary/rotate_vtk' > /dev/null && /usr/bin/python3 -c \"import csv; rows=list(csv.DictReader(open('${CMAKE_BINARY_DIR}/Testing/Temporary/rotate_vtk/rotate.csv'))); cams=[r['camera'] for r in rows]; assert cams==['VTK default (perspective)', 'VTK default, ParallelProjectionOn'], cams; e=[float(r['rel_l2_error']) for r in rows]; assert 0<e[0]<1.5*e[1]+2e-5 and e[1]<1e-3, e; assert all(float(r['first_frame_s'])>0 and float(r['mapper_frame_s'])>0 for r in rows), rows; print('1 passed, 0 failed')\"")
set_tests_properties(CLI.bench_rotate_vtk_camera PROPERTIES LABELS rendering TIMEOUT 300 PASS_REGULAR_EXPRESSION "1 passed")

# Distributed rendering under mpirun (-np 1, 2, 4, oversubscribed on this 2-core machine).
find_program(WSPLAT_MPIRUN NAMES mpirun orterun)
if(WSPLAT_MPIRUN AND WSPLAT_HAVE_MPI)
  add_test(NAME MPI.distributed COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/mpi/test_mpi.sh" $<TARGET_FILE:wsplat>)
  set_tests_properties(MPI.distributed PROPERTIES LABELS mpi TIMEOUT 600 RUN_SERIAL TRUE)
  if(TARGET MakeTestVDB)
    # --sparse under mpirun (issue 24): every rank builds and splats 1/K of the bricks with the
    # whole volume's skip; the sum equals one process (parallel views, the default skip and
    # --skip-below; a cone beam, with the level's depth and obliquity ranges reduced; coarse
    # levels, whose bricks every rank reduces from all of level 0 before splatting 1/K of them).
    set(_svdb "${CMAKE_BINARY_DIR}/Testing/Temporary/mpi_sparse")
    set(_mpirun "'${WSPLAT_MPIRUN}' --allow-run-as-root --oversubscribe")
    add_test(NAME MPI.sparse COMMAND bash -c "set -e; '$<TARGET_FILE:MakeTestVDB>' '${_svdb}.vdb' --blobs 3 --box 300; \
for opt in '--angles 0.3,0.5' '--angles 0.3,0.5 --skip-below 1e-3' '--direction 0.2,0.3,0.93 --camera-distance 400' \
  '--angles 0.3,0.5 --level 2' '--direction 0.2,0.3,0.93 --camera-distance 400 --level 1' \
  '--angles 0.3,0.5 --level auto --error-budget 0.3'; do \
'$<TARGET_FILE:wsplat>' render '${_svdb}.vdb' --sparse --size 96 $opt --output '${_svdb}_1.vti'; \
for np in 2 3; do timeout 120 ${_mpirun} -np $np '$<TARGET_FILE:wsplat>' render '${_svdb}.vdb' --sparse --size 96 $opt --json --output '${_svdb}_n.vti' > '${_svdb}.json'; \
/usr/bin/python3 -c \"import json; d=json.load(open('${_svdb}.json')); assert d['ranks'] == $np, d\"; \
/usr/bin/python3 '${CMAKE_SOURCE_DIR}/Testing/compare_vti.py' '${_svdb}_1.vti' '${_svdb}_n.vti' 1e-6; done; done; echo '1 passed'")
    set_tests_properties(MPI.sparse PROPERTIES LABELS "mpi;io" TIMEOUT 600 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "1 passed")
  else()
    wsplat_skipped_test(MPI.sparse "needs the OpenVDB module (MakeTestVDB)")
  endif()
else()
  if(NOT WSPLAT_MPI)
    set(_no_mpi "built with WSPLAT_MPI=OFF")
  elseif(NOT WSPLAT_HAVE_MPI)
    set(_no_mpi "VTK has no ParallelMPI module")
  else()
    set(_no_mpi "no mpirun found")
  endif()
  wsplat_skipped_test(MPI.distributed "${_no_mpi}")
  wsplat_skipped_test(MPI.sparse "${_no_mpi}")
endif()

# The installed package: an outside project (Examples/ on its own) finds it and builds against it.
add_test(NAME Install.find_package COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/install/test_install.sh"
  "${CMAKE_BINARY_DIR}" "${CMAKE_SOURCE_DIR}")
set_tests_properties(Install.find_package PROPERTIES LABELS install TIMEOUT 900 RUN_SERIAL TRUE
  PASS_REGULAR_EXPRESSION "1 passed")

# The ParaView plugin (ParaView/, built by scripts/setup.sh against Debian's ParaView 5.11 into
# build/paraview): pvbatch under Xvfb; reported as skipped when the plugin was not built.
if(TARGET MakeTestVDB AND WSPLAT_PYTHON_PATH)
  add_test(NAME ParaView.plugin COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/paraview/test_plugin.sh"
    "${CMAKE_BINARY_DIR}" "${CMAKE_SOURCE_DIR}")
  set_tests_properties(ParaView.plugin PROPERTIES LABELS "paraview;rendering" TIMEOUT 600 SKIP_RETURN_CODE 77
    PASS_REGULAR_EXPRESSION "1 passed;skipped:")
  # mpirun -np 1, 2, 3 pvbatch: the X-ray representation in ParaView's parallel rendering.
  add_test(NAME ParaView.parallel COMMAND bash "${CMAKE_SOURCE_DIR}/Testing/paraview/test_parallel.sh"
    "${CMAKE_BINARY_DIR}" "${CMAKE_SOURCE_DIR}")
  set_tests_properties(ParaView.parallel PROPERTIES LABELS "paraview;mpi;rendering" TIMEOUT 900 SKIP_RETURN_CODE 77
    RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION " 0 failed;skipped:")
else()
  wsplat_skipped_test(ParaView.plugin "needs the OpenVDB module and the Python wrapping (MakeTestVDB, waveletsplat)")
  wsplat_skipped_test(ParaView.parallel "needs the OpenVDB module (MakeTestVDB)")
endif()
