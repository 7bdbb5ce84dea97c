#!/usr/bin/env bash
# usage_test.sh — bad flags and flag values: exit 2 with one line naming the cause; --help and --version exit 0.
source "$(dirname "$0")/lib.sh"
TIME_LIMIT=60

expect_ok help "$DIFFENV" --help
expect_ok version "$DIFFENV" --version
expect_ok render_help "$DIFFENV" render --help
grep -q -- '--roughness' "$OUT/render_help.out" || fail "render --help does not list --roughness"

expect_input_error unknown_flag "$DIFFENV" render --bogus -o "$OUT/x.png"
expect_input_error missing_output "$DIFFENV" render
expect_input_error bad_extension "$DIFFENV" render -o "$OUT/x.bmp"
expect_input_error missing_folder "$DIFFENV" render -o "$OUT/no/such/folder/x.png"
expect_input_error bad_size "$DIFFENV" render --size 800by600 -o "$OUT/x.png"
expect_input_error zero_size "$DIFFENV" render --size 0x600 -o "$OUT/x.png"
expect_input_error huge_size "$DIFFENV" render --size 100000x10 -o "$OUT/x.png"
expect_input_error roughness_range "$DIFFENV" render --roughness 1.5 -o "$OUT/x.png"
expect_input_error roughness_nan "$DIFFENV" render --roughness nan -o "$OUT/x.png"
expect_input_error checker_format "$DIFFENV" render --checker 0.1 -o "$OUT/x.png"
expect_input_error checker_range "$DIFFENV" render --checker 0,2 -o "$OUT/x.png"
expect_input_error checker_and_uniform "$DIFFENV" render --checker 0,0.5 --roughness 0.2 -o "$OUT/x.png"
expect_input_error checker_scale "$DIFFENV" render --checker 0,0.5 --checker-scale -1 -o "$OUT/x.png"
expect_input_error camera_format "$DIFFENV" render --camera 1,2 -o "$OUT/x.png"
expect_input_error camera_pitch "$DIFFENV" render --camera 0,120,2 -o "$OUT/x.png"
expect_input_error samples_zero "$DIFFENV" render --samples 0 -o "$OUT/x.png"
expect_input_error frames_zero "$DIFFENV" render --frames 0 -o "$OUT/x.png"
expect_input_error method_name "$DIFFENV" render --method magic -o "$OUT/x.png"
expect_input_error tonemap_name "$DIFFENV" render --tonemap sepia -o "$OUT/x.png"
expect_input_error missing_model "$DIFFENV" render "$OUT/none.glb" -o "$OUT/x.png"
expect_input_error not_a_model "$DIFFENV" render "$OUT/model.obj" -o "$OUT/x.png"
expect_input_error missing_env "$DIFFENV" render --env "$OUT/none.hdr" -o "$OUT/x.png"
expect_input_error unknown_env_name "$DIFFENV" render --env no-such-studio -o "$OUT/x.png"
expect_input_error compare_missing "$DIFFENV" compare "$OUT/a.exr" "$OUT/b.exr"
expect_input_error reference_density "$DIFFENV" reference --density 0 -o "$OUT/x.exr"
# --pyramid is nodes=,density=,tolerance=,build= now: the old LEVELS,TEXELS,RINGS form is refused, by the
# viewer too, before it looks for a display.
expect_input_error pyramid_old_form "$DIFFENV" render --pyramid 32,96,8 -o "$OUT/x.png"
expect_input_error pyramid_range "$DIFFENV" render --pyramid nodes=1 -o "$OUT/x.png"
expect_input_error pyramid_viewer "$DIFFENV" --pyramid build=fast
[ -e "$OUT/x.png" ] && fail "a refused command wrote its output"

# A device index that does not exist is not the user's input error: exit 1 with a clear message.
run_capture bad_device "$DIFFENV" render --device 99 --size 16x16 -o "$OUT/x.png"
[ $RC -eq 1 ] && grep -q 'device' "$OUT/bad_device.err" && pass "bad_device: $(cat "$OUT/bad_device.err")" \
  || fail "bad_device: exit $RC: $(cat "$OUT/bad_device.err")"
finish
