#pragma once
/// The tally behind the "differs from GL" warnings that name drawables
/// (gl_lighting_difference.h, mip_difference.h): how many exceed a figure,
/// and the largest with its drawable.
#include <cstdio>
#include <string>

#include "core/scene/scene.h"

namespace specula {

struct NamedDrawables {
    size_t count = 0;
    double worst = 0.0;
    const DrawableRecord* at = nullptr;
    void add(double diff, double above, const DrawableRecord& d) {
        if (!(diff > above)) return;
        ++count;
        if (diff > worst) worst = diff, at = &d;
    }
    /// The largest figure in 8-bit steps, "12/255".
    std::string worstFigure() const {
        char figure[64];
        std::snprintf(figure, sizeof figure, "%.0f/255", worst * 255.0);
        return figure;
    }
};

}  // namespace specula
