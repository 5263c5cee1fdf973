// The SVG log-log plot of svg_plot.h: decade axes, a grid, series and a legend.
#include "bench/harness/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "host/base/error.h"

namespace rg {
namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

std::string tick_label(int decade) {
  std::ostringstream s;
  if (decade >= -2 && decade <= 3)
    s << std::pow(10.0, decade);
  else
    s << "1e" << decade;
  return s.str();
}

}  // namespace

std::string loglog_svg(const std::vector<PlotSeries>& series, const PlotSettings& st) {
  double x0 = std::numeric_limits<double>::max(), x1 = 0.0;
  double y0 = std::numeric_limits<double>::max(), y1 = 0.0;
  for (const PlotSeries& s : series)
    for (const CostError& p : s.points) {
      if (!(p.seconds > 0.0) || !(p.error > 0.0) || !std::isfinite(p.seconds) ||
          !std::isfinite(p.error))
        throw Error("plot '" + st.title + "': series '" + s.label +
                    "' has a point that is not positive, which a log axis cannot show");
      x0 = std::min(x0, p.seconds);
      x1 = std::max(x1, p.seconds);
      y0 = std::min(y0, p.error);
      y1 = std::max(y1, p.error);
    }
  for (double m : st.y_marks)
    if (m > 0.0) {
      y0 = std::min(y0, m);
      y1 = std::max(y1, m);
    }
  if (x1 <= 0.0) throw Error("plot '" + st.title + "': nothing to plot");
  // Whole decades around the data.
  const int dx0 = static_cast<int>(std::floor(std::log10(x0)));
  const int dx1 = std::max(dx0 + 1, static_cast<int>(std::ceil(std::log10(x1))));
  const int dy0 = static_cast<int>(std::floor(std::log10(y0)));
  const int dy1 = std::max(dy0 + 1, static_cast<int>(std::ceil(std::log10(y1))));
  const double left = 80, right = 20, top = 40, bottom = 60;
  const double pw = st.width - left - right, ph = st.height - top - bottom;
  auto X = [&](double v) { return left + (std::log10(v) - dx0) / (dx1 - dx0) * pw; };
  auto Y = [&](double v) { return top + (dy1 - std::log10(v)) / (dy1 - dy0) * ph; };

  std::ostringstream o;
  o.precision(5);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << st.width << "\" height=\""
    << st.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << st.width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">"
    << esc(st.title) << "</text>\n";
  for (int d = dx0; d <= dx1; ++d) {
    const double x = X(std::pow(10.0, d));
    o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + ph
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << x << "\" y=\"" << top + ph + 18
      << "\" text-anchor=\"middle\">" << tick_label(d) << "</text>\n";
    for (int k = 2; k < 10 && d < dx1; ++k) {
      const double xm = X(k * std::pow(10.0, d));
      o << "<line x1=\"" << xm << "\" y1=\"" << top + ph << "\" x2=\"" << xm << "\" y2=\""
        << top + ph - 5 << "\" stroke=\"#888\"/>\n";
    }
  }
  for (int d = dy0; d <= dy1; ++d) {
    const double y = Y(std::pow(10.0, d));
    o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 6 << "\" y=\"" << y + 4
      << "\" text-anchor=\"end\">" << tick_label(d) << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double m : st.y_marks) {
    if (!(m > 0.0)) continue;
    o << "<line x1=\"" << left << "\" y1=\"" << Y(m) << "\" x2=\"" << left + pw << "\" y2=\""
      << Y(m) << "\" stroke=\"#999\" stroke-dasharray=\"4 4\"/>\n<text x=\"" << left + pw - 4
      << "\" y=\"" << Y(m) - 3 << "\" text-anchor=\"end\" fill=\"#666\">" << m << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << st.height - 15 << "\" text-anchor=\"middle\">"
    << esc(st.x_label) << "</text>\n<text x=\"18\" y=\"" << top + ph / 2
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " << top + ph / 2 << ")\">"
    << esc(st.y_label) << "</text>\n";
  int legend = 0;
  for (const PlotSeries& s : series) {
    if (s.line && s.points.size() > 1) {
      o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"2\" points=\"";
      for (const CostError& p : s.points) o << X(p.seconds) << ',' << Y(p.error) << ' ';
      o << "\"/>\n";
    }
    if (s.markers)
      for (const CostError& p : s.points)
        o << "<circle cx=\"" << X(p.seconds) << "\" cy=\"" << Y(p.error) << "\" r=\"3\" fill=\""
          << s.color << "\"/>\n";
    const double ly = top + 16 + 18 * legend++;
    o << "<rect x=\"" << left + 10 << "\" y=\"" << ly - 9 << "\" width=\"14\" height=\"10\" fill=\""
      << s.color << "\"/>\n<text x=\"" << left + 30 << "\" y=\"" << ly << "\">" << esc(s.label)
      << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace rg
