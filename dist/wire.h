#pragma once
/// Little binary writer and reader for the messages between ranks (all ranks
/// run the same build, so host byte order is fine).
#include <cstdint>
#include <cstring>
#include <string>

#include "core/base/error.h"

namespace specula::dist {

class Writer {
public:
    template <class T>
    Writer& put(const T& v) {
        m_bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
        return *this;
    }
    Writer& str(const std::string& s) {
        put(uint64_t(s.size()));
        m_bytes += s;
        return *this;
    }
    Writer& raw(const void* p, size_t n) {
        m_bytes.append(static_cast<const char*>(p), n);
        return *this;
    }
    std::string take() { return std::move(m_bytes); }

private:
    std::string m_bytes;
};

class Reader {
public:
    explicit Reader(const std::string& b) : m_b(b) {}
    template <class T>
    T get() {
        T v;
        need(sizeof v);
        std::memcpy(&v, m_b.data() + m_at, sizeof v);
        m_at += sizeof v;
        return v;
    }
    std::string str() {
        uint64_t n = get<uint64_t>();
        need(n);
        std::string s = m_b.substr(m_at, n);
        m_at += n;
        return s;
    }
    const char* raw(size_t n) {
        need(n);
        const char* p = m_b.data() + m_at;
        m_at += n;
        return p;
    }

private:
    void need(size_t n) const {
        if (m_at + n > m_b.size()) throw Error("a message between ranks is truncated");
    }
    const std::string& m_b;
    size_t m_at = 0;
};

}  // namespace specula::dist
