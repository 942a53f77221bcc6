#pragma once
/// A vector whose copies share one storage: copying is a pointer copy, and a
/// change through a copy whose storage is shared copies the storage first
/// (copy on write). `share()` hands the storage out read-only, so what an
/// accelerator reads through it stays as it was built whatever later happens
/// to the scene it came from (RenderScene::protoPositions, protoTriangles).
/// Read access is the vector's; writes go through `mut()` or the few
/// mutators below, never through operator[].
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <vector>

namespace specula {

template <class T>
class SharedArray {
public:
    using value_type = T;
    using size_type = size_t;
    using const_iterator = const T*;

    SharedArray() = default;
    SharedArray(std::initializer_list<T> init) : m_v(std::make_shared<std::vector<T>>(init)) {}
    explicit SharedArray(std::vector<T> v) : m_v(std::make_shared<std::vector<T>>(std::move(v))) {}
    SharedArray& operator=(std::vector<T> v) {
        m_v = std::make_shared<std::vector<T>>(std::move(v));
        return *this;
    }

    size_t size() const { return m_v ? m_v->size() : 0; }
    bool empty() const { return size() == 0; }
    size_t capacity() const { return m_v ? m_v->capacity() : 0; }
    const T* data() const { return m_v ? m_v->data() : nullptr; }
    const T& operator[](size_t i) const { return (*m_v)[i]; }
    const T& at(size_t i) const { return m_v->at(i); }
    const T* begin() const { return data(); }
    const T* end() const { return data() + size(); }
    const T& front() const { return m_v->front(); }
    const T& back() const { return m_v->back(); }
    /// The elements as a vector (an empty one when there is no storage).
    const std::vector<T>& get() const {
        static const std::vector<T> kEmpty;
        return m_v ? *m_v : kEmpty;
    }
    /// The storage, read-only, for a holder that must keep it as it is now.
    std::shared_ptr<const std::vector<T>> share() const {
        if (m_v) return m_v;
        static const auto kEmpty = std::make_shared<const std::vector<T>>();
        return kEmpty;
    }
    /// Whether `other` reads this very storage (a copy not changed since).
    bool sharesWith(const std::shared_ptr<const std::vector<T>>& other) const { return m_v && m_v == other; }

    /// The writable storage: copied first when anyone else holds it.
    std::vector<T>& mut() {
        if (!m_v)
            m_v = std::make_shared<std::vector<T>>();
        else if (m_v.use_count() > 1)
            m_v = std::make_shared<std::vector<T>>(*m_v);
        return *m_v;
    }
    void push_back(const T& x) { mut().push_back(x); }
    void reserve(size_t n) { mut().reserve(n); }
    void resize(size_t n) { mut().resize(n); }
    void clear() { m_v.reset(); }
    void shrink_to_fit() { mut().shrink_to_fit(); }
    template <class It>
    void append(It first, It last) {
        std::vector<T>& v = mut();
        v.insert(v.end(), first, last);
    }

private:
    std::shared_ptr<std::vector<T>> m_v;  // null: empty
};

}  // namespace specula
