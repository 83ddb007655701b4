/* A stand-in for Windows' bcryptprimitives.dll, for the win64 test under Wine only; it never goes
 * into the FMU.
 *
 * Rust's standard library on Windows 10 and later draws its random seeds (HashMap's keys) from
 * ProcessPrng, which bcryptprimitives.dll exports. Wine 8 has no such DLL, so the FMU's DLL would
 * not load; placed beside the importer, this one serves ProcessPrng from BCryptGenRandom, which
 * Wine's bcrypt.dll has. Windows 10 and later have the real one, and the FMU needs nothing more.
 *
 * Built by python/tests/test_platforms.py with
 *   x86_64-w64-mingw32-gcc -shared -O2 -o bcryptprimitives.dll bcryptprimitives.c -lbcrypt
 */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!BCRYPT_SUCCESS(BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG))) {
            return FALSE;
        }
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
