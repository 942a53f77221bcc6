#pragma once
/// The triangles GL draws a primitive set as. osg::TriangleIndexFunctor, but
/// quads and quad strips are split along the diagonal GL's drivers take with
/// the provoking vertex last (GL's default; Mesa's gallium draw module and
/// OSG's own LineSegmentIntersector split them so): a quad (0, 1, 2, 3) into
/// (0, 1, 3) and (1, 2, 3), a quad strip's quad (0, 1, 3, 2) into (2, 0, 3)
/// and (0, 1, 3). Both keep the quad's winding and its provoking vertex (3)
/// as their last corner. The split matters wherever a quad's corners differ:
/// their colours, normals or texture coordinates are interpolated over the
/// triangles, and GL's per-vertex lighting is (docs/rendering-model.md,
/// "Per-vertex lighting"). Extraction and the OSG accelerators' tables use it.
#include <osg/TriangleIndexFunctor>

namespace specula {

template <class T>
class GlTriangleIndexFunctor : public osg::TriangleIndexFunctor<T> {
public:
    void drawArrays(GLenum mode, GLint first, GLsizei count) override {
        if (mode == GL_QUADS) {
            for (GLsizei i = 3; i < count; i += 4) quad(unsigned(first + i - 3));
        } else if (mode == GL_QUAD_STRIP) {
            for (GLsizei i = 3; i < count; i += 2) strip(unsigned(first + i - 3));
        } else {
            osg::TriangleIndexFunctor<T>::drawArrays(mode, first, count);
        }
    }
    void drawElements(GLenum mode, GLsizei count, const GLubyte* indices) override { elements(mode, count, indices); }
    void drawElements(GLenum mode, GLsizei count, const GLushort* indices) override { elements(mode, count, indices); }
    void drawElements(GLenum mode, GLsizei count, const GLuint* indices) override { elements(mode, count, indices); }

private:
    template <class Index>
    void elements(GLenum mode, GLsizei count, const Index* idx) {
        if (mode != GL_QUADS && mode != GL_QUAD_STRIP) {
            osg::TriangleIndexFunctor<T>::drawElements(mode, count, idx);
            return;
        }
        if (!idx || count == 0) return;
        const GLsizei step = mode == GL_QUADS ? 4 : 2;
        for (GLsizei i = 3; i < count; i += step) {
            const Index* q = idx + (i - 3);
            if (mode == GL_QUADS) {
                this->operator()(q[0], q[1], q[3]);
                this->operator()(q[1], q[2], q[3]);
            } else {
                this->operator()(q[2], q[0], q[3]);
                this->operator()(q[0], q[1], q[3]);
            }
        }
    }
    void quad(unsigned p) {
        this->operator()(p, p + 1, p + 3);
        this->operator()(p + 1, p + 2, p + 3);
    }
    void strip(unsigned p) {
        this->operator()(p + 2, p, p + 3);
        this->operator()(p, p + 1, p + 3);
    }
};

}  // namespace specula
