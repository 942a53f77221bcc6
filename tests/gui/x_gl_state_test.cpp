// A GL view hands its context back in GL's default client-array state.
// Views share one context (compare-gl draws several in a row, the workbench
// draws ImGui between frames); each new osg::State assumes those defaults.
// When a frame left the last geometry's arrays enabled, the next view never
// disabled them and Mesa read a stale texture-coordinate array with another
// geometry's indices, past its end (AddressSanitizer caught it on the second
// view of the texture-units scene).
#include <GL/gl.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "glview/gl_reference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

/// The client arrays still enabled, by name; empty when all are off.
std::vector<std::string> enabledClientArrays() {
    std::vector<std::string> on;
    GLint active = 0;
    glGetIntegerv(GL_CLIENT_ACTIVE_TEXTURE, &active);
    if (active != GL_TEXTURE0) on.push_back("client active texture unit " + std::to_string(active - GL_TEXTURE0));
    const struct {
        GLenum array;
        const char* name;
    } fixed[] = {{GL_VERTEX_ARRAY, "vertex"},
                 {GL_NORMAL_ARRAY, "normal"},
                 {GL_COLOR_ARRAY, "colour"},
                 {GL_SECONDARY_COLOR_ARRAY, "secondary colour"},
                 {GL_FOG_COORD_ARRAY, "fog coordinate"}};
    for (const auto& f : fixed)
        if (glIsEnabled(f.array)) on.push_back(f.name);
    GLint units = 0;
    glGetIntegerv(GL_MAX_TEXTURE_COORDS, &units);
    for (GLint u = 0; u < units; ++u) {
        glClientActiveTexture(GLenum(GL_TEXTURE0 + u));
        if (glIsEnabled(GL_TEXTURE_COORD_ARRAY)) on.push_back("texture coordinates of unit " + std::to_string(u));
    }
    glClientActiveTexture(GL_TEXTURE0);
    GLint buffer = 0;
    glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &buffer);
    if (buffer != 0) on.push_back("array buffer " + std::to_string(buffer));
    return on;
}

TEST(GuiGlState, AFrameLeavesTheContextsClientArraysAtGlDefaults) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    ASSERT_TRUE(enabledClientArrays().empty()) << "a fresh context";
    // Three units of coordinates on the panel, two on the floor, none on the
    // texgen'd torus: the scene that showed the stale array.
    const std::string path = ::specula::test::sourcePath("scenes/texture-units.osgt");
    osg::ref_ptr<osg::Node> root = loadSceneFile(path);
    RenderSettings s;
    s.width = 160;
    s.height = 120;
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root.get(), path, extractOptionsFor(s), warnings);
    for (int view = 0; view < 2; ++view) {
        const glview::GlReference ref = glview::renderGlReference(root.get(), scene, s, 0.0);
        size_t covered = 0;
        for (uint8_t c : ref.coverage) covered += c;
        EXPECT_GT(covered, ref.coverage.size() / 50) << "view " << view << " drew the scene";
        std::string left;
        for (const std::string& a : enabledClientArrays()) left += " [" + a + "]";
        EXPECT_TRUE(left.empty()) << "view " << view << " left enabled:" << left;
    }
}

}  // namespace
}  // namespace specula::gui
