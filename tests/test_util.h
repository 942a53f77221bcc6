#pragma once
/// Helpers for building small analytic OSG scenes in tests and rendering them.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/Material>
#include <osg/Program>
#include <osg/TexGen>
#include <string>
#include <vector>

#include "core/render/renderer.h"

// Which sanitizer the tests are built with (gcc defines __SANITIZE_*__,
// clang answers __has_feature): SPECULA_TEST_ASAN under AddressSanitizer,
// SPECULA_TEST_SANITIZED under it or ThreadSanitizer.
#if defined(__SANITIZE_ADDRESS__)
#define SPECULA_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SPECULA_TEST_ASAN 1
#endif
#endif
#if defined(SPECULA_TEST_ASAN) || defined(__SANITIZE_THREAD__)
#define SPECULA_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SPECULA_TEST_SANITIZED 1
#endif
#endif

namespace specula::test {

/// Runs `fn` in a forked child; returns its exit code (99 if it threw,
/// 128 + the signal if it was killed). The child has only the forking
/// thread: code that hands work to a pool made earlier in the process
/// (OpenEXR's, after any EXR write) waits there forever. Such code runs in a
/// fresh process instead (gtest's threadsafe death tests; hardening_test.cpp).
template <class Fn>
int inChild(Fn fn) {
    std::fflush(nullptr);
    pid_t pid = fork();
    if (pid == 0) {
        int code = 1;
        try {
            code = fn();
        } catch (...) {
            code = 99;
        }
        _exit(code);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// True in CI (environment SPECULA_CI=1), where the shared models folder and
/// povray are part of the machine: their absence is then a failure.
bool inCi();
/// Whether the shared models folder (SPECULA_MODELS_DIR) holds .osgt files.
bool haveModels();
/// Whether `root` (read from `path`) has anything to trace. A scene that
/// extraction refuses because it holds no triangles (a particle effect, a
/// point cloud: files from elsewhere do) is not: the refusal must name the
/// file, and the note is printed so a test that passes over it says so.
/// Any other extraction error is thrown on.
bool traceable(osg::Node* root, const std::string& path);
/// Whether povray is on PATH.
bool havePovray();

/// A prerequisite the test needs: when `cond` is false, a skip that names
/// `reason` (streamed), or in CI a failure with it. Use in a test body or SetUp.
#define SPECULA_REQUIRE_OR_SKIP(cond, reason)                                                         \
    do {                                                                                              \
        if (!(cond)) {                                                                                \
            if (::specula::test::inCi()) GTEST_FAIL() << reason << " (required in CI: SPECULA_CI=1)"; \
            GTEST_SKIP() << reason;                                                                   \
        }                                                                                             \
    } while (0)

/// A quad in the plane z = `z`, from (x0,y0) to (x1,y1), normal +Z, CCW seen from above.
osg::ref_ptr<osg::Geometry> makeQuad(float x0, float y0, float x1, float y1, float z, bool withNormals = true);
/// A quad with corners a, b, c, d (CCW seen from the side its normal points to) and normal `n`.
osg::ref_ptr<osg::Geometry> makeQuad4(osg::Vec3 a, osg::Vec3 b, osg::Vec3 c, osg::Vec3 d, osg::Vec3 n);
/// A UV sphere of `slices` x `stacks` quads (as indexed triangles) with exact per-vertex normals.
osg::ref_ptr<osg::Geometry> makeSphere(osg::Vec3 center, float radius, int slices, int stacks);
/// A Material with explicit front-and-back components and colour mode OFF.
osg::ref_ptr<osg::Material> makeMaterial(osg::Vec4 ambient, osg::Vec4 diffuse, osg::Vec4 specular = {0, 0, 0, 1},
                                         float shininess = 0, osg::Vec4 emission = {0, 0, 0, 1});
/// A LightSource with light `num` at `pos` (w=0: directional), enabled on `enableOn`.
osg::ref_ptr<osg::LightSource> makeLight(int num, osg::Vec4 pos, osg::Vec4 diffuse, osg::Vec4 specular,
                                         osg::Vec4 ambient, osg::StateSet* enableOn);
/// A LightModel with the given global ambient (one-sided unless `twoSided`).
osg::ref_ptr<osg::LightModel> makeLightModel(osg::Vec4 ambient, bool twoSided = false);
/// A size x size GL_LUMINANCE checkerboard of check x check texel squares, 0 and 255.
osg::ref_ptr<osg::Image> checkerImage(int size, int check);
/// An unlit floor quad at z = 0 (named "floor") over [x0,x1] x [y0,y1] with uv = (x * su, y * sv),
/// `img` on unit 0 as a LINEAR_MIPMAP_LINEAR, LINEAR, REPEAT texture.
osg::ref_ptr<osg::Geode> floorGeode(float x0, float y0, float x1, float y1, float su, float sv, osg::Image* img);
/// Settings for a size x size image (1 thread, fovy 30) seen from `eye` towards `center`, under `mip`.
RenderSettings viewFrom(Vec3 eye, Vec3 center, Vec3 up, int size, MipMode mip);
/// A 4 x 4 grey panel of Phong exponent `shininess` facing the camera on the
/// z axis (z = 0, named "panel"), lit along the axis by a directional light
/// (the headlight's case): GL's infinite viewer puts the highlight's peak all
/// over it, a viewer at the eye only at its centre. `localViewerModel` adds a
/// LightModel that asks for a local viewer.
osg::ref_ptr<osg::Group> shinyPanel(float shininess, bool localViewerModel = false);
/// Unit 0 of `ss` reads `tex` at the coordinates texgen makes in `mode`,
/// the texel replacing the colour (TexEnv REPLACE).
void mapWithTexgen(osg::StateSet* ss, osg::Texture* tex, osg::TexGen::Mode mode);
/// Camera at (0, 0, 1) looking down -Z, up +Y, 90 degrees, 1 thread, depth 0:
/// an n x n image spans [-1, 1]^2 in the plane z = 0, pixel centres on a
/// regular grid; eye space is world space shifted by the eye.
RenderSettings topView(int n);
/// An unlit ball (named "ball") of radius 1.2 at the origin, `slices` x
/// `stacks` cells, its colour replaced by a texture whose coordinates texgen
/// makes in `mode`: for SPHERE_MAP a 64 x 64 ramp (red along s, green along t),
/// for REFLECTION_MAP and NORMAL_MAP a cube map of six 32 x 32 ramps (blue
/// naming the face); LINEAR filters without mip maps, CLAMP_TO_EDGE. Smooth,
/// so a shift of the coordinates shows as a change of colour everywhere.
osg::ref_ptr<osg::Group> texgenBall(osg::TexGen::Mode mode, int slices = 8, int stacks = 4);
/// A GLSL program with a fragment shader (gl_FragColor = gl_Color): one
/// osg::Program GL shades with (an empty one is OSG's fixed function).
osg::ref_ptr<osg::Program> makeShadedProgram();
/// Sets an OVERALL colour on `g`.
void setOverallColor(osg::Geometry* g, osg::Vec4 c);
/// Turns GL_LIGHTING off on the node's state set.
void setUnlit(osg::Node* n);
/// A Geode holding `g`.
osg::ref_ptr<osg::Geode> geodeOf(osg::Geometry* g, const std::string& name = "");

/// The GL 2.1 lighting model (docs/rendering-model.md, section 3), written out independently
/// of the engine in double precision, for expected values in analytic tests.
struct RefLight {
    osg::Vec4d position;  // w = 0: directional, (x, y, z) towards the light
    osg::Vec3d ambient, diffuse{1, 1, 1}, specular{1, 1, 1};
    double kc = 1, kl = 0, kq = 0;
    osg::Vec3d spotDir{0, 0, -1};
    double cutoffDeg = 180, exponent = 0;
};
struct RefSide {
    osg::Vec3d emission, ambient, diffuse, specular;
    double shininess = 0;
};
osg::Vec3d mul(const osg::Vec3d& a, const osg::Vec3d& b);
osg::Vec3d unit(osg::Vec3d v);
/// I = E + Ag*Am + sum att*spot*(Al*Am + Dl*Dm*max(N.L,0) + Sl*Sm*max(R.V,0)^s) at point p with
/// normal n seen from eye (Blinn: (N.H)^s), GL's rule that a light with N.L <= 0 adds no
/// specular, clamped per channel.
osg::Vec3d referenceColor(osg::Vec3d p, osg::Vec3d n, osg::Vec3d eye, const RefSide& m, osg::Vec3d globalAmbient,
                          const std::vector<RefLight>& lights, bool blinn = false);

/// w x h pixels, one thread, the camera on +z at `distance` looking at the
/// origin with y up: the view of the small analytic and GL cases.
RenderSettings viewDownZ(int width, int height, double distance = 4);
/// Prepares and renders a graph; returns the image.
Image renderGraph(osg::Node* root, const RenderSettings& s, RayCounts* rays = nullptr);
/// The 8-bit value of a channel as the tracer writes it.
int byteOf(float v);
/// Absolute path of a file in the repository.
std::string sourcePath(const std::string& rel);
/// Runs the CLI; returns its exit code and fills `output` with stdout+stderr.
/// `environment`: "NAME=value ..." set for that run only.
int runSpecula(const std::string& args, std::string* output = nullptr, const std::string& environment = "");
/// The same, stdout and stderr apart (JSON on stdout, warnings on stderr).
int runSpeculaSplit(const std::string& args, std::string* out, std::string* err);

/// A graph prepared with `settings` and a Tracer over it, for tracing single
/// rays and pixels without rendering whole images.
class TraceScene {
public:
    TraceScene(osg::Node* root, const RenderSettings& settings);
    // The Tracer refers to m_ps.scene and m_settings by address: not movable.
    TraceScene(const TraceScene&) = delete;
    TraceScene& operator=(const TraceScene&) = delete;
    /// Colour of pixel (x, y), as the renderer computes it.
    Vec3 pixel(int x, int y, TraceRecorder* rec = nullptr);
    /// Colour seen along the ray from the camera's eye through world point `target`.
    Vec3 towards(Vec3 target, TraceRecorder* rec = nullptr);
    const RenderScene& scene() const { return m_ps.scene; }
    const Tracer& tracer() const { return *m_tracer; }
    const Accelerator& accel() const { return *m_ps.accel; }
    const RenderSettings& settings() const { return m_settings; }
    const std::vector<std::string>& warnings() const { return m_ps.warnings; }
    RayCounts counts;

private:
    RenderSettings m_settings;
    PreparedScene m_ps;
    std::unique_ptr<Tracer> m_tracer;
};

/// Every step of a trace, as the TraceRecorder hooks report it.
struct RecordedRay {
    int parent = -1;
    RayKind kind = RayKind::Primary;
    Ray ray;
    Vec3 weight;
    int depthLeft = 0;
    bool hasHit = false;
    Hit hit;
    SurfaceHit surface;
    std::vector<LightTerm> lights;
    bool hasLocal = false;
    LocalTerms local;
    Vec3 color;
};
class Recorder : public TraceRecorder {
public:
    std::vector<RecordedRay> rays;
    int beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft) override;
    void hit(int rayId, const Hit& hit, const SurfaceHit& sh) override;
    void light(int rayId, const LightTerm& term) override;
    void local(int rayId, const LocalTerms& terms) override;
    void endRay(int rayId, Vec3 color) override;
};

/// A fresh folder under the system temp folder, removed (with its contents) on destruction.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return m_path; }
    std::string file(const std::string& name) const { return m_path + "/" + name; }
    /// Names of the entries in the folder, sorted.
    std::vector<std::string> list() const;

private:
    std::string m_path;
};

/// Splits CSV text into rows of fields (double-quoted fields may hold commas; "" is a quote).
std::vector<std::vector<std::string>> parseCsv(const std::string& text);
bool fileExists(const std::string& path);
std::string readFileBytes(const std::string& path);
void writeFileBytes(const std::string& path, const std::string& bytes);
/// Double-quotes `s` for a shell command line.
std::string shellQuote(const std::string& s);

// ---- scene-file attack fixtures (the read policy's tests, CLI and workbench) ----

/// Writes root { quad "quad" at `quadZ` (two triangles), ProxyNode "proxy"
/// naming `ref` } to `path`; false when OSG cannot write it. The quad keeps
/// the scene loadable when the reference is refused.
bool writeProxyScene(const std::string& path, const std::string& ref, float quadZ = 0);

/// A loopback TCP listener that counts the connections it accepts (answering
/// each with an empty 404), so a test can prove a load reached no network.
class LoopbackListener {
public:
    LoopbackListener();
    ~LoopbackListener();
    LoopbackListener(const LoopbackListener&) = delete;
    LoopbackListener& operator=(const LoopbackListener&) = delete;
    int port() const { return m_port; }  // 0 when it could not listen
    int connections() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    int m_port = 0;
};

}  // namespace specula::test
