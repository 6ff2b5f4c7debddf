add_executable(cli_tests points_csv_test.cpp)
target_link_libraries(cli_tests PRIVATE skelgi_scene GTest::gtest_main skelgi_warnings)
gtest_discover_tests(cli_tests)

# The CLI's limits and output safety, end to end through `skelgi`.
if(TARGET skelgi)
  set(out ${CMAKE_BINARY_DIR}/test-out/cli)
  # expect_error FRAGMENT CMD...: exit code 1 and a "skelgi: error: ...FRAGMENT..." line on stderr.
  set(expect_error "expect_error() { e=\"$1\"; shift; m=$(\"$@\" 2>&1 >/dev/null); rc=$?; echo \"$m\"; test $rc -eq 1 && echo \"$m\" | grep -q \"^skelgi: error: .*$e\"; }")
  function(skelgi_cli_limit_test name script)
    add_test(NAME ${name} COMMAND sh -c "${expect_error}; ${script}")
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "S=$<TARGET_FILE:skelgi>;O=${out};T=${CMAKE_CURRENT_SOURCE_DIR}"
                         TIMEOUT 300)
  endfunction()
  # Limits: res 2048 names the bytes it would need; the triangle and texture caps name themselves.
  skelgi_cli_limit_test(cli.skeleton_res_2048_refused
    "expect_error 'need [0-9][0-9]* bytes' $S skeleton builtin:cornell --res 2048 && expect_error 'needs [0-9][0-9]* bytes .* over the budget' $S skeleton builtin:cornell --res 1024 --memory-mib 64")
  skelgi_vulkan_tests(cli.skeleton_res_2048_refused)  # the GPU voxelizer's context is made first
  skelgi_cli_limit_test(cli.triangle_cap
    "expect_error 'exceeds the limit 150000002 (from max_triangles)' $S info $T/too_many_triangles.gltf")
  skelgi_cli_limit_test(cli.texture_cap
    "expect_error 'max_texture_size' $S info ${CMAKE_SOURCE_DIR}/tests/corpus/cases/obj_texture_2.obj")
  # --range: MIN,MAX with 0 < MIN < MAX, for the irradiance and reference views only; the default range
  # (percentiles) and a given one are echoed.
  skelgi_cli_limit_test(cli.render_range
    "mkdir -p $O && expect_error \"--range '5,1': expected MIN,MAX\" $S render builtin:cornell --view irradiance --range 5,1 --out $O/r.png --force && expect_error \"--range '0,1'\" $S render builtin:cornell --view irradiance --range 0,1 --out $O/r.png --force && expect_error \"--range 'a,b'\" $S render builtin:cornell --view irradiance --range a,b --out $O/r.png --force && expect_error 'applies to --view irradiance and reference only' $S render builtin:cornell --view final --range 1,5 --out $O/r.png --force && $S render builtin:cornell --view irradiance --width 64 --height 160 --range 0.5,20 --out $O/r.png --force | grep -q 'range 0.5..20 W/m^2 (--range)' && $S render builtin:cornell --view irradiance --width 64 --height 160 --out $O/r.png --force | grep -q 'W/m^2 (2nd-98th percentile)'")
  skelgi_vulkan_tests(cli.render_range)
  # The region transport through render and the headless view (its own regions drive the lookup) and the
  # refusal of a bad name.
  skelgi_cli_limit_test(cli.render_transport
    "mkdir -p $O && $S render builtin:two-rooms --heuristic transport --view indirect --width 64 --height 48 --out $O/t.png --force | grep -q 'transport skeleton res' && $S view builtin:cornell --headless --heuristic transport --width 64 --height 48 --out $O/view_transport --force | grep -q '(transport res' && expect_error 'expected backward, forward, reflective or transport' $S render builtin:cornell --heuristic sideways --out $O/t.png --force")
  skelgi_vulkan_tests(cli.render_transport)
  # Output safety: an existing file outside the default folder is refused (before any work), --force replaces it.
  skelgi_cli_limit_test(cli.skeleton_out_exists
    "rm -rf $O/sk && mkdir -p $O/sk && echo old > $O/sk/skeleton.json && expect_error 'skeleton.json: exists; pass --force' $S skeleton builtin:cornell --res 16 --cpu-voxelizer --out $O/sk && test \"$(cat $O/sk/skeleton.json)\" = old && $S skeleton builtin:cornell --res 16 --cpu-voxelizer --out $O/sk --force > /dev/null && grep -q edges $O/sk/skeleton.json && ! ls $O/sk | grep -q tmp")
  # --res auto builds on its trial's grid: the same skeleton.json and grid.vti as one CPU build at the
  # resolution it picks, the voxelizer line naming the trial; estimate --res auto gives that build's points.
  skelgi_cli_limit_test(cli.skeleton_res_auto_reuses_its_trial
    "rm -rf $O/auto $O/one && mkdir -p $O && r=$($S skeleton builtin:two-rooms --res auto --out $O/auto | tee $O/auto.txt | sed -n 's/^resolution auto: res \\([0-9]*\\):.*/\\1/p') && test -n \"$r\" && grep -q \"voxelizer *cpu (the --res auto trial's grid)\" $O/auto.txt && $S skeleton builtin:two-rooms --res $r --cpu-voxelizer --out $O/one > /dev/null && cmp $O/auto/skeleton.json $O/one/skeleton.json && cmp $O/auto/grid.vti $O/one/grid.vti && $S estimate builtin:two-rooms --points $T/two_rooms_points.csv --res auto --heuristic backward --json 2> /dev/null > $O/est_auto.json && $S estimate builtin:two-rooms --points $T/two_rooms_points.csv --res $r --heuristic backward --json > $O/est_one.json && python3 -c \"import json, sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); sys.exit(a['points'] != b['points'])\" $O/est_auto.json $O/est_one.json")
  skelgi_cli_limit_test(cli.sweep_out_exists
    "rm -rf $O/sw && mkdir -p $O/sw && echo old > $O/sw/headline.md && expect_error 'headline.md: exists; pass --force' $S sweep builtin:cornell --out $O/sw && test \"$(cat $O/sw/headline.md)\" = old")
  skelgi_cli_limit_test(cli.compare_out_exists
    "mkdir -p $O && echo old > $O/compare.md && expect_error 'compare.md: exists; pass --force' $S compare builtin:cornell --out $O/compare.md && test \"$(cat $O/compare.md)\" = old")
  # --node-spacing of estimate, compare and sweep: reaches the skeleton, is echoed, bad values refused.
  add_test(NAME cli.node_spacing COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/node_spacing_test.sh $<TARGET_FILE:skelgi>
           ${CMAKE_SOURCE_DIR} ${out}/node_spacing)
  set_tests_properties(cli.node_spacing PROPERTIES TIMEOUT 300)
  if(TARGET skelgi_engine)
    # A scene without lights or cameras through render, view, compare, bench and info (dark_scene_test.py).
    find_package(Python3 REQUIRED COMPONENTS Interpreter)
    file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/xdg-runtime)
    add_test(NAME cli.dark_scene_defaults
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/dark_scene_test.py $<TARGET_FILE:skelgi> ${out}/dark_scene)
    # `skelgi bench --json` prints each block once (bench_json_test.py).
    add_test(NAME cli.bench_json_blocks_once
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/bench_json_test.py $<TARGET_FILE:skelgi>)
    # `skelgi sweep --light-move` on a tiny case: its JSON, plots and the refusal of bad budgets (light_move_test.py).
    add_test(NAME cli.sweep_light_move
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/light_move_test.py $<TARGET_FILE:skelgi> ${out}/light_move)
    set_tests_properties(cli.dark_scene_defaults cli.bench_json_blocks_once cli.sweep_light_move PROPERTIES
                         ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime" TIMEOUT 300)
    skelgi_vulkan_tests(cli.dark_scene_defaults cli.bench_json_blocks_once cli.sweep_light_move)
  endif()
endif()
