// The renderer's rows (Tracer::traceSpan) light a primary packet's hits on
// SSE lanes; Tracer::tracePixel lights each hit alone with the scalar code.
// The two must agree bit for bit, ray and culling counts included.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "tests/test_util.h"

using namespace specula;

namespace {

struct Variant {
    const char* name;
    SpecularModel specular;
    int spp;
    bool cullBackFacing;  // off: the scalar path, a control that must agree too
};

}  // namespace

TEST(TracerPacketLanes, SpansShadeEveryBundledSceneAsTracePixelDoes) {
    const char* scenes[] = {"cornell-box",      "fragment-state", "glass",       "mirror-lights",
                            "spot-attenuation", "texture-units",  "two-mirrors", "wrap-texenv"};
    const Variant variants[] = {{"phong", SpecularModel::Phong, 1, true},
                                {"blinn, 2 spp", SpecularModel::Blinn, 2, true},
                                {"phong, back-facing shadow rays cast", SpecularModel::Phong, 1, false}};
    for (const char* name : scenes) {
        for (const Variant& v : variants) {
            RenderSettings s;
            s.width = 61;  // not a multiple of the packet: partial packets at each row's end
            s.height = 37;
            s.specular = v.specular;
            s.spp = v.spp;
            s.cullBackFacing = v.cullBackFacing;
            s.mip = MipMode::Trilinear;
            PreparedScene ps = prepareSceneFile(test::sourcePath(std::string("scenes/") + name + ".osgt"), s);
            const Tracer tracer(ps.scene, *ps.accel, s);
            RayCounts span, single;
            std::vector<Vec3> row(size_t(s.width));
            size_t lit = 0, differing = 0;
            for (int y = 0; y < s.height; ++y) {
                tracer.traceSpan(0, s.width, y, row.data(), span);
                for (int x = 0; x < s.width; ++x) {
                    const Vec3 want = tracer.tracePixel(x, y, single);
                    if (std::memcmp(&want, &row[size_t(x)], sizeof(Vec3)) != 0 && differing++ == 0)
                        ADD_FAILURE() << name << " (" << v.name << "): pixel (" << x << ", " << y << ") span "
                                      << row[size_t(x)].x << " " << row[size_t(x)].y << " " << row[size_t(x)].z
                                      << ", tracePixel " << want.x << " " << want.y << " " << want.z;
                    lit += want != ps.scene.background;
                }
            }
            EXPECT_EQ(differing, 0u) << name << " (" << v.name << ")";
            EXPECT_GT(lit, size_t(s.width * s.height) / 40) << name << ": the frame shows the scene";
            EXPECT_EQ(span.primary, single.primary) << name;
            EXPECT_EQ(span.shadow, single.shadow) << name << " (" << v.name << ")";
            EXPECT_EQ(span.reflection, single.reflection) << name;
            EXPECT_EQ(span.refraction, single.refraction) << name;
            EXPECT_EQ(span.culledSpotCone, single.culledSpotCone) << name << " (" << v.name << ")";
            EXPECT_EQ(span.culledBackFacing, single.culledBackFacing) << name << " (" << v.name << ")";
        }
    }
}
