
# test_safety (real-time layer; doctest). The "scenario" suite (~10 s) is its own CTest entry.
add_executable(test_safety test_safety.cpp)
target_link_libraries(test_safety PRIVATE armctl::armctl)
add_test(NAME test_safety COMMAND test_safety --test-suite-exclude=scenario)
add_test(NAME test_safety_scenario COMMAND test_safety --test-suite=scenario)
