// Transparent huge pages for the heap, which glibc turns on only from the environment
// (GLIBC_TUNABLES=glibc.malloc.hugetlb=1, read at process start). A render allocates
// and first touches some hundreds of MB (photon stores, photon maps, fragment lists,
// driver buffers); in 4 KiB pages each first touch is a page fault. On the 2-core VMs we
// measure on, 119 MB took 370-430 ms to allocate and clear, 12-17 ms in 2 MiB pages, and
// the default cornell-box render went from 4.6 s to 3.5 s.
#pragma once

namespace rg {

// Runs the program again (execv of /proc/self/exe, same arguments) with the tunable
// added to GLIBC_TUNABLES, unless it is there already or RASTERGI_HUGE_PAGES=0. Returns
// only where it does not re-run: set already, turned off, or the exec failed (the
// process then goes on in small pages). Call first thing in main().
void use_huge_pages(char** argv);

}  // namespace rg
