// `specula compare-gl SCENE [render flags] [--out PREFIX] [--json]`: the scene
// drawn by OSG's own GL pipeline (offscreen) and traced from the same camera,
// compared in display space (eval/gl_compare.h; docs/testing.md, "The GL comparison").
#include <cstdio>
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/renderer.h"
#include "core/scene/scene_graph_map.h"
#include "eval/gl_compare.h"
#ifdef SPECULA_HAVE_GLVIEW
#include "glview/gl_context.h"
#include "glview/gl_reference.h"
#endif

namespace specula::cli {

int compareGlCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("compare-gl");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("compare-gl: expected exactly one SCENE file");
    RenderSettings s;
    // GL filters a mip-mapped texture (OSG's default min filter,
    // LINEAR_MIPMAP_LINEAR) between levels: the tracer is compared with
    // trilinear filtering unless --mip or a preset says otherwise.
    s.mip = MipMode::Trilinear;
    applyRenderFlags(a, s);
    const std::string* prefix = a.get("--out");
    const bool json = a.has("--json");
    const std::string glPath = prefix ? *prefix + "-gl.png" : "", tracedPath = prefix ? *prefix + "-traced.png" : "",
                      diffPath = prefix ? *prefix + "-diff.png" : "";
    if (prefix)
        for (const std::string& p : {glPath, tracedPath, diffPath}) checkImageOutputPath(p);
#ifndef SPECULA_HAVE_GLVIEW
    throw Error("compare-gl: this build has no GL renderer (configured with -DSPECULA_BUILD_GUI=OFF)");
#else
    // The one simulation time both renders show: extraction poses the
    // tracer's scene at it (--time) and the GL view draws its frame at it.
    const double simulationTime = s.time;

    PreparedScene ps = prepareSceneFile(a.positional[0], s);
    for (const auto& w : ps.warnings) std::cerr << "warning: " << w << "\n";
    ThreadPool pool(s.threads);
    RenderOutcome traced = renderPrepared(ps, s, pool);
    TracedPixelClasses classes = classifyTracedPixels(ps.scene, *ps.accel, s, pool);
    glview::GlReference gl;
    {
        glview::OffscreenContext context;
        gl = glview::renderGlReference(ps.graph->root.get(), ps.scene, s, simulationTime);
    }
    GlComparison c = compareWithGl(gl.rgb, gl.coverage, traced.image, classes);
    if (prefix) {
        Image glImage(gl.width, gl.height);
        for (size_t i = 0; i < glImage.pixels.size(); ++i)
            glImage.pixels[i] = Vec3(gl.rgb[3 * i] / 255.f, gl.rgb[3 * i + 1] / 255.f, gl.rgb[3 * i + 2] / 255.f);
        writeImage(glImage, glPath);
        writeImage(traced.image, tracedPath);
        writeImage(c.heatMap, diffPath);
    }
    if (json) {
        nlohmann::json j = glComparisonJson(c);
        j["scene"] = a.positional[0];
        j["depth"] = s.depth;
        j["spp"] = s.spp;
        j["mip"] = toString(s.mip);
        j["simulation_time"] = simulationTime;
        if (prefix) j["images"] = {{"gl", glPath}, {"traced", tracedPath}, {"diff", diffPath}};
        std::cout << j.dump(2) << "\n";
        return 0;
    }
    char line[256];
    std::cout << a.positional[0] << ": GL against traced, " << c.width << "x" << c.height << ", depth " << s.depth
              << "\n";
    std::snprintf(line, sizeof line, "  coverage mismatch       %.3f%% of all pixels\n", 100 * c.coverageMismatch);
    std::cout << line;
    std::snprintf(line, sizeof line, "  both cover              %zu pixels: mean |diff| %.2f/255, %.2f%% over 48/255\n",
                  c.bothCovered, c.meanAbsDiff, 100 * c.shareStrong);
    std::cout << line;
    std::snprintf(line, sizeof line, "  no shadow/mirror/glass  %zu pixels: mean |diff| %.2f/255, %.2f%% over 48/255\n",
                  c.direct, c.directMeanAbsDiff, 100 * c.directShareStrong);
    std::cout << line;
    if (prefix) std::cout << "  wrote " << glPath << ", " << tracedPath << ", " << diffPath << "\n";
    return 0;
#endif
}

}  // namespace specula::cli
