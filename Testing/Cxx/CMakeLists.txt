# C++ tests
