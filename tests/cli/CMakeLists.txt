# The tools' shared CLI layer (tools/cli) and each migrated tool's command line: unknown
# options and bad values refused with the option named, --help listing the options scripts use.
add_executable(parallax_cli_tests cli_test.cpp)
target_link_libraries(parallax_cli_tests PRIVATE parallax_tools_cli GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_cli_tests DISCOVERY_MODE PRE_TEST)

# cli_smoke(NAME TARGET "PREFIX" NUMERIC_OPTION OUT_OF_RANGE_VALUE OPTION...): the tool's
# command line (see cli_smoke_test.sh); PREFIX is its subcommand and required options, the
# options listed are those scripts and docs use.
function(cli_smoke name target prefix numeric out_of_range)
  if(TARGET ${target})
    add_test(NAME CliSmoke.${name}
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke_test.sh
                     "$<TARGET_FILE:${target}> ${prefix}" ${numeric} ${out_of_range} ${ARGN})
  endif()
endfunction()

set(dqn_env_options --no-memory --memory-horizon --memory-keep --proximity-gain
    --proximity-range --heading-gain --max-range --shield --shield-config --shield-horizon
    --shield-margin --shield-levels --shield-memory --shield-memory-keep --shield-memory-body
    --shield-unseen --no-shield-unseen --shield-unseen-exempt --shield-turn-in-place
    --no-shield-turn-in-place --shield-keep-turn --no-shield-keep-turn --half-occlusion
    --max-steps --observation --models --depth-mode)
cli_smoke(DqnTrain parallax-dqn train-dqn --episodes 0 ${dqn_env_options} --world --validate
          --validate-every --validate-shield --seed --episodes --envs --threads --recipe
          --no-shield --double --no-double --huber --no-huber --dueling --nstep --gamma --lr
          --target-sync --eps-start --eps-end --eps-decay-steps --shield-penalty --quiet
          --init-model --snapshot-every --report --model)
cli_smoke(DqnEval parallax-dqn eval-policy --max-steps 0 ${dqn_env_options} --worlds
          --dynamic --controller --model --memory --no-shield --apf-attract --apf-repulse
          --apf-influence --apf-turn --apf-slow --dwa-heading --dwa-clear --dwa-speed --dwa-cap
          --dwa-horizon --trace --gap --maps --seed --report)
cli_smoke(Hil parallax-hil "" --timeout-s -1 --world --can --clock --out --report --firmware
          --firmware-kind --fw-arg --models --sim --timeout-s --wall-timeout-s --seed --channel
          --save-every --strip-frames --kill-sim-at-s --restart-sim-after-s --restart-duration-s
          --kill-fw-at-s --stop-fw-at-s --cont-fw-after-s --cpu-hog-at-s --cpu-hog-s --cpu-hog-cpu
          --sim-arg --faults --can-key --end-grace-s --quiet)
cli_smoke(Sim parallax-sim "" --duration-s -1 --world --dump --convert-sdf --can --clock --channel
          --duration-s --no-stop-at-goal --log --report --trajectory --map --encoder-noise
          --save-frames --save-every --progress --progress-every-s --faults --can-key
          --firmware-timeout-s --max-speed --run-on-firmware-lost --quiet)
cli_smoke(Soak parallax-soak "--out ${CMAKE_CURRENT_BINARY_DIR}/not-written" --sim-hours 0 --out --sim-hours --first-seed --timeout-s --models
          --hil --sim --firmware --worlds --missions --fw-arg --realtime --fw-realtime
          --no-compare-lockstep)
cli_smoke(LatencyRun parallax-latency "run --out ${CMAKE_CURRENT_BINARY_DIR}/not-written" --runs 0
          --out --runs --world --timeout-s --no-realtime --models --hil --sim --firmware --fw-arg)
cli_smoke(FaultsRun parallax-faults "run --matrix m.json --out ${CMAKE_CURRENT_BINARY_DIR}/not-written"
          --jobs 0 --matrix --out --row --jobs --models --hil --sim --firmware)
cli_smoke(EvalPerception parallax-eval-perception
          "--report ${CMAKE_CURRENT_BINARY_DIR}/not-written.json" --count 0 --seed --count --report
          --run --model --cones --objects --occlusion --box)
cli_smoke(GenDataset parallax-gen-dataset "--out ${CMAKE_CURRENT_BINARY_DIR}/not-written"
          --views-per-world 0 --out --train --val --test --seed --views-per-world)
cli_smoke(DetectorTrain parallax-train-detector "train --data not-read --run not-written"
          --epochs 0 --data --threads --run --epochs --batch --lr --seed --widths --depth --head
          --limit --resume --init)
cli_smoke(DetectorExport parallax-train-detector
          "export --data not-read --run not-read --model not-written" --calib 0 --data --threads
          --run --model --calib --golden --bench --seed)
cli_smoke(Candecode parallax-candecode not-read.log --every 0 --every --can-key)
cli_smoke(Cannode parallax-cannode controller --duration-s 0 --can --duration-s --log --can-key
          --quiet)
cli_smoke(Drive parallax-drive "" --duration-s -1 --world --can --clock --duration-s --can-key
          --quiet)
if(PARALLAX_WITH_DDS)
  cli_smoke(Monitor parallax-monitor "" --rate 0 --domain --config --once --no-colour --no-color
            --rate --goal --frame --stamp-from-odom --estop --release --watch)
  cli_smoke(DdsDemo parallax-dds-demo "" --seconds -1 --domain --config --seconds)
endif()
