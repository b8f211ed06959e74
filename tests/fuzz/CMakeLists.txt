# libFuzzer targets and their corpus replays (tests/fuzz/README.md).
