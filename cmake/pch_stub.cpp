// The stand-in source of the targets that make the precompiled headers (cmake/pch.cmake):
// compiled with the precompiled header forced in first, it only has to exist.
#ifdef RIDESENSE_PCH_STUB_MAIN
int main() { return 0; }
#endif
