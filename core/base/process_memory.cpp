#include "core/base/process_memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace specula {

namespace {

/// A "Key:   1234 kB" line of /proc/self/status, in bytes; 0 when absent.
uint64_t statusKilobytes(const char* key) {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    uint64_t bytes = 0;
    const size_t n = std::strlen(key);
    while (std::fgets(line, sizeof line, f)) {
        if (std::strncmp(line, key, n) != 0 || line[n] != ':') continue;
        unsigned long long kb = 0;
        if (std::sscanf(line + n + 1, "%llu", &kb) == 1) bytes = uint64_t(kb) * 1024;
        break;
    }
    std::fclose(f);
    return bytes;
}

}  // namespace

uint64_t peakRssBytes() {
    if (uint64_t b = statusKilobytes("VmHWM")) return b;
    rusage u{};
    if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
    return uint64_t(u.ru_maxrss) * 1024;  // kilobytes on Linux
}

uint64_t currentRssBytes() {
    return statusKilobytes("VmRSS");
}

uint64_t physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return 0;
    return uint64_t(pages) * uint64_t(page);
}

std::string formatBytes(uint64_t bytes) {
    static const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
    double v = double(bytes);
    int u = 0;
    while (v >= 1000.0 && u < 6) {
        v /= 1000.0;
        ++u;
    }
    char buf[32];
    if (u == 0)
        std::snprintf(buf, sizeof buf, "%llu bytes", (unsigned long long)bytes);
    else
        std::snprintf(buf, sizeof buf, v < 10 ? "%.2f %s" : v < 100 ? "%.1f %s" : "%.0f %s", v, units[u]);
    return buf;
}

}  // namespace specula
