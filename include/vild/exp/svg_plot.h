#pragma once
// Line and scatter figures as standalone SVG (no scripts, no web fonts): the report's learning curves and
// Figure 11. Each series is drawn as a polyline (lines) or circles (markers), with an optional shaded band
// (mean ± SE) and error bars; every drawn series carries class="series" and data-points="N" so a test can find
// what was plotted.

#include <string>
#include <vector>

namespace vild::exp {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;       // same length; non-finite points are skipped
  std::vector<double> lo, hi;     // empty, or the same length as y: a band (lines) or error bars (markers)
};

enum class PlotStyle { kLines, kMarkers };

struct PlotSpec {
  std::string title;
  std::string x_label, y_label;
  PlotStyle style = PlotStyle::kLines;
  std::vector<PlotSeries> series;
  std::vector<std::string> x_categories;  // non-empty: x are indices into these, drawn as category ticks
  int width = 560, height = 340;          // px (the legend adds a row of 18 px per 3-4 series)
  std::string id = "fig";                 // unique within a page (the clip path's id)
};

// The figure as one <svg> element (with the XML namespace, so it is also a valid file on its own).
std::string RenderSvg(const PlotSpec& spec);

// "Nice" axis ticks covering [lo, hi]: about `target` of them, at 1, 2 or 5 × 10^n steps.
std::vector<double> NiceTicks(double lo, double hi, int target = 5);

// Text escaped for HTML and SVG element content and attribute values.
std::string EscapeXml(const std::string& text);

}  // namespace vild::exp
