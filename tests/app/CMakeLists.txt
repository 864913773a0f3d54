# End-to-end tests of the executables. Names: app/<test>.
sp_add_test(app cli SOURCES test_cli.cpp DEPS sp_core sp_core_io sp_lab TIMEOUT 600)
target_compile_definitions(test_app_cli PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_cli symphoto-cli)
sp_add_test(app cli_calibrate SOURCES test_cli_calibrate.cpp DEPS Qt6::Gui TIMEOUT 300)
target_compile_definitions(test_app_cli_calibrate PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_cli_calibrate symphoto-cli)
sp_add_test(app journal SOURCES test_journal.cpp DEPS sp_core_io TIMEOUT 300)
target_compile_definitions(test_app_journal PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_journal symphoto-cli)
# The report at a small size in CI: every scene, every method, the sweep, plots, stability.
sp_add_test(app bench SOURCES test_bench.cpp DEPS Qt6::Gui LABELS bench TIMEOUT 1200)
target_compile_definitions(test_app_bench PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_bench symphoto-cli)
# The documents against the program: synopses, the man page, and every example run.
sp_add_test(app docs SOURCES test_docs.cpp DEPS Qt6::Gui sp_hw TIMEOUT 1200)
target_compile_definitions(test_app_docs PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_docs symphoto-cli)
# What the command line says to a new user: summary, units, checks, suggestions, refusals.
sp_add_test(app cli_messages SOURCES test_cli_messages.cpp DEPS sp_core_io TIMEOUT 600)
target_compile_definitions(test_app_cli_messages PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_cli_messages symphoto-cli)
# Every file the CLI reads, damaged at random: no crash, no hang, no output left by a refusal.
sp_add_test(app mutated_inputs SOURCES test_mutated_inputs.cpp DEPS sp_core_io TIMEOUT 900)
target_compile_definitions(test_app_mutated_inputs PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_mutated_inputs symphoto-cli)
# A session directory that refuses writes (full disk, read-only): pause, resume, Ctrl-C, no
# partial file. Mounts a small tmpfs as root, else uses the SP_TEST_WRITE_FAULT hook.
sp_add_test(app session_storage SOURCES test_session_storage.cpp DEPS sp_core_io sp_lab TIMEOUT 300)
target_compile_definitions(test_app_session_storage PRIVATE SP_CLI_PATH="$<TARGET_FILE:symphoto-cli>")
add_dependencies(test_app_session_storage symphoto-cli)
