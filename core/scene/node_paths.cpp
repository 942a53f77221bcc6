// The drawables' node paths as one shared trie (NodePathTable,
// core/scene/scene.h) and the records' accessors that read it.
#include <string>
#include <unordered_map>
#include <vector>

#include "core/scene/scene.h"

namespace specula {

struct NodePathTable::Lookup {
    std::unordered_map<std::string, uint32_t> names;
    std::unordered_map<uint64_t, uint32_t> entries;  // (parent + 1) << 32 | name -> entry
};

namespace {
uint64_t entryKey(uint32_t parent, uint32_t name) {
    return (uint64_t(uint32_t(parent + 1)) << 32) | name;
}
}  // namespace

NodePathTable::NodePathTable() = default;
NodePathTable::~NodePathTable() = default;
NodePathTable::NodePathTable(const NodePathTable& o)
    : m_entries(o.m_entries), m_chars(o.m_chars), m_nameEnd(o.m_nameEnd) {}
NodePathTable& NodePathTable::operator=(const NodePathTable& o) {
    if (this != &o) {
        m_entries = o.m_entries;
        m_chars = o.m_chars;
        m_nameEnd = o.m_nameEnd;
        m_lookup.reset();
    }
    return *this;
}

uint32_t NodePathTable::child(uint32_t parent, const std::string& name) {
    if (!m_lookup) {
        m_lookup = std::make_unique<Lookup>();
        uint32_t start = 0;
        for (uint32_t i = 0; i < m_nameEnd.size(); ++i) {
            m_lookup->names.emplace(m_chars.substr(start, m_nameEnd[i] - start), i);
            start = m_nameEnd[i];
        }
        for (uint32_t e = 0; e < m_entries.size(); ++e)
            m_lookup->entries.emplace(entryKey(m_entries[e].parent, m_entries[e].name), e);
    }
    auto [n, newName] = m_lookup->names.emplace(name, uint32_t(m_nameEnd.size()));
    if (newName) {
        m_chars += name;
        m_nameEnd.push_back(uint32_t(m_chars.size()));
    }
    auto [e, newEntry] = m_lookup->entries.emplace(entryKey(parent, n->second), uint32_t(m_entries.size()));
    if (newEntry) m_entries.push_back({parent, n->second});
    return e->second;
}

std::vector<std::string> NodePathTable::names(uint32_t entry) const {
    std::vector<std::string> out;
    for (uint32_t e = entry; e != kTop && e < m_entries.size(); e = m_entries[e].parent) {
        const uint32_t n = m_entries[e].name, start = n ? m_nameEnd[n - 1] : 0;
        out.push_back(m_chars.substr(start, m_nameEnd[n] - start));
    }
    return {out.rbegin(), out.rend()};
}

std::string NodePathTable::pathString(uint32_t entry, std::vector<uint32_t>* nameEnds) const {
    std::string s;
    bool first = true;
    for (const std::string& name : names(entry)) {
        if (!first) s += '/';
        first = false;
        s += name;
        if (nameEnds) nameEnds->push_back(uint32_t(s.size()));
    }
    return s;
}

void NodePathTable::seal() {
    m_lookup.reset();
    m_entries.shrink_to_fit();
    m_chars.shrink_to_fit();
    m_nameEnd.shrink_to_fit();
}

uint64_t NodePathTable::bytes() const {
    return uint64_t(m_entries.size()) * sizeof(Entry) + m_chars.size() + uint64_t(m_nameEnd.size()) * sizeof(uint32_t);
}

std::string DrawableRecord::pathString() const {
    return paths ? paths->pathString(path) : std::string();
}

std::vector<uint32_t> DrawableRecord::nameEnds() const {
    std::vector<uint32_t> ends;
    if (paths) paths->pathString(path, &ends);
    return ends;
}

std::vector<std::string> DrawableRecord::pathNames() const {
    return paths ? paths->names(path) : std::vector<std::string>();
}

}  // namespace specula
