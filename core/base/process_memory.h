#pragma once
/// What the operating system says about this process's memory and the
/// machine's: the peak resident set (the timings JSON's `memory.peak_rss_bytes`)
/// and the physical memory the default flattening budget is a share of
/// (docs/performance.md, "Memory").
#include <cstdint>
#include <string>

namespace specula {

/// The largest resident set this process has had so far, in bytes
/// (/proc/self/status VmHWM; getrusage's ru_maxrss where that is missing). 0 if unknown.
uint64_t peakRssBytes();
/// The resident set now, in bytes (/proc/self/status VmRSS). 0 if unknown.
uint64_t currentRssBytes();
/// Physical memory of the machine (sysconf pages times page size). 0 if unknown.
uint64_t physicalMemoryBytes();

/// The bytes a vector's elements take (its size, not its capacity).
template <class V>
uint64_t elementBytes(const V& v) {
    return uint64_t(v.size()) * sizeof(typename V::value_type);
}

/// "12.3 GB", "640 kB", "17 bytes": decimal units, three significant digits.
std::string formatBytes(uint64_t bytes);

}  // namespace specula
