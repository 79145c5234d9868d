/* bcryptprimitives.dll for Wine 8, which lacks it: Rust's Windows standard
 * library imports ProcessPrng from it (present on Windows 10 and later), so
 * without this the FMU's DLL does not load under Wine. Test equipment only,
 * put beside the test host's .exe (the first place Windows looks for a DLL);
 * never shipped in an FMU. ProcessPrng is documented to always succeed. */
#include <windows.h>
#include <ntsecapi.h> /* RtlGenRandom (advapi32's SystemFunction036) */

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!RtlGenRandom(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
