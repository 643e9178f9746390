// The source of ridesense_pch_exe (cmake/build_time.cmake), the target that makes the
// tools' precompiled header. No definitions of its own: a macro defined here or on its command
// line but not in the tools' would make GCC refuse the header for them.
int main() { return 0; }
