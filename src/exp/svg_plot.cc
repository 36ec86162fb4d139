// Standalone SVG figures (vild/exp/svg_plot.h).
#include "vild/exp/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace vild::exp {

namespace {

// Tableau 10 and one more, the matplotlib default cycle readers know.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79"};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

std::string Num(double v) {  // coordinates: two decimals are sub-pixel
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// A tick label: 1.5M, 500k, 0.25, -300.
std::string TickLabel(double v, double step, double span_max) {
  if (std::fabs(v) < step * 1e-6) return "0";
  char buf[32];
  auto decimals = [](double s) { return std::max(0, static_cast<int>(-std::floor(std::log10(s) + 1e-9))); };
  if (span_max >= 1e6) {
    std::snprintf(buf, sizeof buf, "%.*fM", decimals(step / 1e6), v / 1e6);
  } else if (span_max >= 1e4) {
    std::snprintf(buf, sizeof buf, "%.*fk", decimals(step / 1e3), v / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", decimals(step), v);
  }
  std::string s = buf;
  if (s == "-0" || s == "-0k" || s == "-0M") s = s.substr(1);
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Empty() const { return !(lo <= hi); }
};

}  // namespace

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(hi))) {  // one value: a tick at it
    return {lo};
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;  // of 1, 2, 5 and 10 x mag, the one whose tick count is nearest the target (ties: the wider)
  int best = 1 << 30;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double s = m * mag;
    const int count = static_cast<int>(std::floor(hi / s + 1e-9) - std::ceil(lo / s - 1e-9)) + 1;
    if (std::abs(count - target) <= best) {
      best = std::abs(count - target);
      step = s;
    }
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string RenderSvg(const PlotSpec& spec) {
  // Data ranges, with the bands and error bars.
  Range xr, yr;
  size_t drawn = 0;
  for (const PlotSeries& s : spec.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
      if (i < s.lo.size()) yr.Add(s.lo[i]);
      if (i < s.hi.size()) yr.Add(s.hi[i]);
      ++drawn;
    }
  }
  if (!spec.x_categories.empty()) {
    xr.Add(-0.5);
    xr.Add(static_cast<double>(spec.x_categories.size()) - 0.5);
  }
  if (xr.Empty()) xr = {0.0, 1.0};
  if (spec.style == PlotStyle::kMarkers && spec.x_categories.empty()) {  // markers whole at the edges
    const double pad = 0.03 * (xr.hi - xr.lo);
    xr.lo -= pad;
    xr.hi += pad;
  }
  if (yr.Empty()) yr = {0.0, 1.0};
  if (xr.hi - xr.lo < 1e-12) { xr.lo -= 0.5; xr.hi += 0.5; }
  if (yr.hi - yr.lo < 1e-12 * std::max(1.0, std::fabs(yr.hi))) {
    const double pad = std::max(1e-3, std::fabs(yr.hi) * 0.05);
    yr.lo -= pad;
    yr.hi += pad;
  }
  std::vector<double> yticks = NiceTicks(yr.lo, yr.hi, 5);
  if (yticks.size() > 1) {  // the y axis ends on ticks
    const double step = yticks[1] - yticks[0];
    yr.lo = std::floor(yr.lo / step + 1e-9) * step;
    yr.hi = std::ceil(yr.hi / step - 1e-9) * step;
    yticks = NiceTicks(yr.lo, yr.hi, 5);
  }
  std::vector<double> xticks;
  if (spec.x_categories.empty()) xticks = NiceTicks(xr.lo, xr.hi, 6);

  // Layout: title on top, plot, x label, then the legend in rows below.
  const int left = 66, right = 14, top = spec.title.empty() ? 12 : 30;
  size_t longest = 0;  // legend columns as wide as the longest label (about 6.5 px per character at 11 px)
  for (const PlotSeries& s : spec.series) longest = std::max(longest, s.label.size());
  const int legend_col = std::max(110, 24 + static_cast<int>(6.5 * static_cast<double>(longest)));
  const int legend_per_row = std::max(1, (spec.width - left) / legend_col);
  const int legend_rows = spec.series.empty() ? 0 : (static_cast<int>(spec.series.size()) + legend_per_row - 1) / legend_per_row;
  const int bottom = 46 + 18 * legend_rows;
  const int height = spec.height + 18 * legend_rows;
  const double pw = spec.width - left - right, ph = height - top - bottom;
  auto px = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto py = [&](double y) { return top + ph - (y - yr.lo) / (yr.hi - yr.lo) * ph; };
  const double span_x = std::max(std::fabs(xr.lo), std::fabs(xr.hi));
  const double span_y = std::max(std::fabs(yr.lo), std::fabs(yr.hi));

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"figure\" id=\"" << EscapeXml(spec.id) << "\" width=\"" << spec.width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << spec.width << " " << height << "\" data-series=\"" << spec.series.size()
    << "\" data-points=\"" << drawn << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<title>" << EscapeXml(spec.title) << "</title>\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  if (!spec.title.empty()) {
    o << "<text x=\"" << spec.width / 2 << "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">"
      << EscapeXml(spec.title) << "</text>\n";
  }
  // Grid and ticks.
  o << "<g class=\"axes\" stroke=\"#dddddd\" stroke-width=\"1\">\n";
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  for (double t : yticks) {
    o << "<line x1=\"" << left << "\" x2=\"" << Num(left + pw) << "\" y1=\"" << Num(py(t)) << "\" y2=\"" << Num(py(t))
      << "\"/>\n";
  }
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  for (double t : xticks) {
    o << "<line y1=\"" << top << "\" y2=\"" << Num(top + ph) << "\" x1=\"" << Num(px(t)) << "\" x2=\"" << Num(px(t))
      << "\"/>\n";
  }
  o << "</g>\n<g class=\"ticks\" fill=\"#333333\">\n";
  for (double t : yticks) {
    o << "<text x=\"" << left - 6 << "\" y=\"" << Num(py(t) + 4) << "\" text-anchor=\"end\">"
      << TickLabel(t, ystep, span_y) << "</text>\n";
  }
  for (double t : xticks) {
    o << "<text x=\"" << Num(px(t)) << "\" y=\"" << Num(top + ph + 15) << "\" text-anchor=\"middle\">"
      << TickLabel(t, xstep, span_x) << "</text>\n";
  }
  for (size_t i = 0; i < spec.x_categories.size(); ++i) {
    o << "<text x=\"" << Num(px(static_cast<double>(i))) << "\" y=\"" << Num(top + ph + 15)
      << "\" text-anchor=\"middle\">" << EscapeXml(spec.x_categories[i]) << "</text>\n";
  }
  o << "</g>\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << Num(pw) << "\" height=\"" << Num(ph)
    << "\" fill=\"none\" stroke=\"#333333\"/>\n";
  o << "<text x=\"" << Num(left + pw / 2) << "\" y=\"" << Num(top + ph + 32) << "\" text-anchor=\"middle\">"
    << EscapeXml(spec.x_label) << "</text>\n";
  o << "<text transform=\"translate(14 " << Num(top + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << EscapeXml(spec.y_label) << "</text>\n";

  // Series, clipped to the plot area.
  o << "<clipPath id=\"" << EscapeXml(spec.id) << "-clip\"><rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << Num(pw) << "\" height=\""
    << Num(ph) << "\"/></clipPath>\n<g clip-path=\"url(#" << EscapeXml(spec.id) << "-clip)\">\n";
  for (size_t si = 0; si < spec.series.size(); ++si) {
    const PlotSeries& s = spec.series[si];
    const char* color = kPalette[si % kPaletteSize];
    std::vector<size_t> idx;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) idx.push_back(i);
    }
    const bool has_band = s.lo.size() == s.y.size() && s.hi.size() == s.y.size();
    o << "<g class=\"series\" data-label=\"" << EscapeXml(s.label) << "\" data-points=\"" << idx.size() << "\">\n";
    if (spec.style == PlotStyle::kLines) {
      if (has_band && idx.size() > 1) {
        o << "<polygon class=\"band\" fill=\"" << color << "\" fill-opacity=\"0.18\" stroke=\"none\" points=\"";
        for (size_t i : idx) o << Num(px(s.x[i])) << "," << Num(py(std::isfinite(s.hi[i]) ? s.hi[i] : s.y[i])) << " ";
        for (auto it = idx.rbegin(); it != idx.rend(); ++it) {
          o << Num(px(s.x[*it])) << "," << Num(py(std::isfinite(s.lo[*it]) ? s.lo[*it] : s.y[*it])) << " ";
        }
        o << "\"/>\n";
      }
      o << "<polyline class=\"line\" fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.6\" points=\"";
      for (size_t i : idx) o << Num(px(s.x[i])) << "," << Num(py(s.y[i])) << " ";
      o << "\"/>\n";
      if (idx.size() == 1) {  // a single point is invisible as a line
        o << "<circle cx=\"" << Num(px(s.x[idx[0]])) << "\" cy=\"" << Num(py(s.y[idx[0]])) << "\" r=\"3\" fill=\"" << color
          << "\"/>\n";
      }
    } else {
      for (size_t i : idx) {
        if (has_band && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i])) {
          o << "<line stroke=\"" << color << "\" x1=\"" << Num(px(s.x[i])) << "\" x2=\"" << Num(px(s.x[i])) << "\" y1=\""
            << Num(py(s.lo[i])) << "\" y2=\"" << Num(py(s.hi[i])) << "\"/>";
        }
        o << "<circle cx=\"" << Num(px(s.x[i])) << "\" cy=\"" << Num(py(s.y[i])) << "\" r=\"3.5\" fill=\"" << color
          << "\"/>\n";
      }
      if (idx.size() > 1) {  // a thin guide through the markers
        o << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-opacity=\"0.5\" points=\"";
        for (size_t i : idx) o << Num(px(s.x[i])) << "," << Num(py(s.y[i])) << " ";
        o << "\"/>\n";
      }
    }
    o << "</g>\n";
  }
  o << "</g>\n";

  // Legend.
  o << "<g class=\"legend\">\n";
  for (size_t si = 0; si < spec.series.size(); ++si) {
    const int row = static_cast<int>(si) / legend_per_row, col = static_cast<int>(si) % legend_per_row;
    const double lx = left + col * static_cast<double>(legend_col), ly = top + ph + 48 + row * 18.0;
    o << "<rect x=\"" << Num(lx) << "\" y=\"" << Num(ly - 8) << "\" width=\"14\" height=\"8\" fill=\""
      << kPalette[si % kPaletteSize] << "\"/><text x=\"" << Num(lx + 18) << "\" y=\"" << Num(ly) << "\">"
      << EscapeXml(spec.series[si].label) << "</text>\n";
  }
  o << "</g>\n</svg>\n";
  return o.str();
}

}  // namespace vild::exp
