#include "app/gui/tradeoff.h"

#include <algorithm>

#include "app/gui/app_state.h"
#include "eval/format.h"

namespace specula::gui {

std::string variedText(const SweepRow& r) {
    std::string s;
    for (const auto& [k, v] : r.varied) s += (s.empty() ? "" : " ") + k + "=" + v;
    return s.empty() ? "base" : s;
}

std::string plotNumber(double v) {
    return text::fmt("%.4g", v);
}

Plot plotOf(const SweepResult& r) {
    return plotOf(r, r.metric);
}

Plot plotOf(const SweepResult& r, ErrorMetric metric) {
    Plot p;
    p.metric = metric;
    std::vector<SweepRow> marked;  // the front on `metric`, marked on copies (no error maps in the workbench's rows)
    for (const SweepRow& row : r.rows) {
        marked.push_back(row);
        marked.back().flipMap = {};
    }
    markPareto(marked, metric);
    for (size_t i = 0; i < r.rows.size(); ++i) {
        PlotPoint q;
        q.row = i;
        q.time = r.rows[i].timeMedian;
        q.rmse = r.rows[i].error.rmse;
        q.error = metricValue(r.rows[i].error, metric);
        q.pareto = marked[i].pareto;
        p.points.push_back(q);
        if (q.pareto) p.front.push_back(i);
    }
    std::sort(p.front.begin(), p.front.end(), [&](size_t a, size_t b) {
        const PlotPoint &x = p.points[a], &y = p.points[b];
        const double cx = metricCost(r.rows[x.row].error, metric), cy = metricCost(r.rows[y.row].error, metric);
        return x.time != y.time ? x.time < y.time : cx < cy;
    });
    return p;
}

void setMetric(TradeoffState& t, ErrorMetric metric) {
    t.metric = metric;
    if (t.plotted) t.plot = plotOf(*t.plotted, metric);
}

void setStatus(TradeoffState& t, const SweepStatus& status) {
    t.status = status;
    if (status.result == t.plotted) return;
    t.plotted = status.result;
    t.plot = t.plotted ? plotOf(*t.plotted, t.metric) : Plot{};
    t.hovered = -1;
    t.applied = -1;
}

bool applyPoint(AppState& app, size_t k) {
    TradeoffState& t = app.tradeoff;
    if (!t.plotted || k >= t.plot.points.size()) return false;
    const SweepRow& row = t.plotted->rows[t.plot.points[k].row];
    RenderSettings s = row.settings;
    s.camera = app.edit.camera;  // the view stays where the user put it
    app.edit = s;
    t.applied = int(k);
    app.log.info("trade-off: applied " + variedText(row) + " (" + plotNumber(row.timeMedian) + " s, RMSE " +
                 plotNumber(row.error.rmse) + ")");
    return true;
}

}  // namespace specula::gui
