/*
 * Test-only stand-in for Windows 10's bcryptprimitives.dll, which wine 8 lacks: Rust's
 * standard library on Windows imports ProcessPrng from it (for HashMap's random keys).
 * This one forwards to RtlGenRandom (advapi32's SystemFunction036). It is placed beside the
 * test importer only, never in crane.fmu: real Windows has the system DLL.
 */
#include <windows.h>
#include <ntsecapi.h>

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) { return RtlGenRandom(data, (ULONG)len); }
