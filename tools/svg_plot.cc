#include "hmpc/tools/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace hmpc::tools {
namespace {

constexpr double kWidth = 1200;
constexpr double kHeight = 980;
constexpr const char* kGuideColor = "#2b8a3e";
constexpr const char* kExecutedColor = "#1864ab";
constexpr const char* kPredictedColor = "#f08c00";
constexpr const char* kBoxColor = "#868e96";

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  return buffer;
}

// For labels: at most 4 significant digits, no trailing zeros ("-5", "12.5").
std::string Short(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", v);
  return buffer;
}

// A "nice" tick step for a range: 1, 2 or 5 times a power of ten, about 6 ticks.
double TickStep(double range) {
  const double raw = range / 6.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * power) return m * power;
  }
  return 10.0 * power;
}

std::string Escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Maps data coordinates (a, b) to a panel's pixels.
class Panel {
 public:
  Panel(double left, double top, double width, double height, double a_min, double a_max,
        double b_min, double b_max, bool equal_aspect)
      : left_(left), top_(top), width_(width), height_(height) {
    if (equal_aspect) {
      // Same scale on both axes, so that boxes and turns look as they are.
      const double scale = std::min(width / (a_max - a_min), height / (b_max - b_min));
      const double a_mid = 0.5 * (a_min + a_max);
      const double b_mid = 0.5 * (b_min + b_max);
      a_min = a_mid - 0.5 * width / scale;
      a_max = a_mid + 0.5 * width / scale;
      b_min = b_mid - 0.5 * height / scale;
      b_max = b_mid + 0.5 * height / scale;
    }
    a_min_ = a_min;
    a_max_ = a_max;
    b_min_ = b_min;
    b_max_ = b_max;
  }

  double X(double a) const { return left_ + (a - a_min_) / (a_max_ - a_min_) * width_; }
  double Y(double b) const { return top_ + height_ - (b - b_min_) / (b_max_ - b_min_) * height_; }

  void Frame(std::ostringstream& svg, const std::string& title, const std::string& a_label,
             const std::string& b_label) const {
    svg << "<rect x='" << left_ << "' y='" << top_ << "' width='" << width_ << "' height='"
        << height_ << "' fill='white' stroke='#343a40'/>\n";
    const double a_step = TickStep(a_max_ - a_min_);
    for (double a = std::ceil(a_min_ / a_step) * a_step; a <= a_max_; a += a_step) {
      svg << "<line x1='" << Number(X(a)) << "' y1='" << top_ << "' x2='" << Number(X(a))
          << "' y2='" << top_ + height_ << "' stroke='#e9ecef'/>\n"
          << "<text x='" << Number(X(a)) << "' y='" << top_ + height_ + 14
          << "' font-size='11' text-anchor='middle'>"
          << Number(std::abs(a) < 1e-9 * a_step ? 0.0 : a) << "</text>\n";
    }
    const double b_step = TickStep(b_max_ - b_min_);
    for (double b = std::ceil(b_min_ / b_step) * b_step; b <= b_max_; b += b_step) {
      svg << "<line x1='" << left_ << "' y1='" << Number(Y(b)) << "' x2='" << left_ + width_
          << "' y2='" << Number(Y(b)) << "' stroke='#e9ecef'/>\n"
          << "<text x='" << left_ - 4 << "' y='" << Number(Y(b) + 4)
          << "' font-size='11' text-anchor='end'>" << Number(std::abs(b) < 1e-9 * b_step ? 0.0 : b)
          << "</text>\n";
    }
    svg << "<text x='" << left_ + width_ / 2 << "' y='" << top_ - 8
        << "' font-size='14' font-weight='bold' text-anchor='middle'>" << Escape(title)
        << "</text>\n"
        << "<text x='" << left_ + width_ / 2 << "' y='" << top_ + height_ + 30
        << "' font-size='12' text-anchor='middle'>" << Escape(a_label) << "</text>\n"
        << "<text x='" << left_ - 42 << "' y='" << top_ + height_ / 2
        << "' font-size='12' text-anchor='middle' transform='rotate(-90 " << left_ - 42 << " "
        << top_ + height_ / 2 << ")'>" << Escape(b_label) << "</text>\n";
  }

  void Polyline(std::ostringstream& svg, const std::vector<Eigen::Vector2d>& points,
                const std::string& style) const {
    if (points.empty()) return;
    svg << "<polyline fill='none' " << style << " points='";
    for (const Eigen::Vector2d& p : points)
      svg << Number(X(p.x())) << "," << Number(Y(p.y())) << " ";
    svg << "'/>\n";
  }

  void Dots(std::ostringstream& svg, const std::vector<Eigen::Vector2d>& points, double radius,
            const std::string& color) const {
    for (const Eigen::Vector2d& p : points) {
      svg << "<circle cx='" << Number(X(p.x())) << "' cy='" << Number(Y(p.y())) << "' r='" << radius
          << "' fill='" << color << "'/>\n";
    }
  }

  void Rect(std::ostringstream& svg, double a0, double b0, double a1, double b1,
            const std::string& style) const {
    svg << "<rect x='" << Number(X(a0)) << "' y='" << Number(Y(b1)) << "' width='"
        << Number(X(a1) - X(a0)) << "' height='" << Number(Y(b0) - Y(b1)) << "' " << style
        << "/>\n";
  }

  void ClipStart(std::ostringstream& svg, const std::string& id) const {
    svg << "<clipPath id='" << id << "'><rect x='" << left_ << "' y='" << top_ << "' width='"
        << width_ << "' height='" << height_ << "'/></clipPath>\n<g clip-path='url(#" << id
        << ")'>\n";
  }

 private:
  double left_, top_, width_, height_;
  double a_min_ = 0, a_max_ = 1, b_min_ = 0, b_max_ = 1;
};

std::vector<Eigen::Vector2d> Project(const std::vector<Eigen::Vector3d>& points, int a, int b) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.emplace_back(p[a], p[b]);
  return out;
}

// One geometric view (axes a, b of the world frame).
// Whether the flown path's projection on x-y enters the box's footprint.
bool CrossesFootprint(const std::vector<Eigen::Vector3d>& path, const geometry::Box& box) {
  return std::any_of(path.begin(), path.end(), [&box](const Eigen::Vector3d& p) {
    return p.x() >= box.min_W.x() && p.x() <= box.max_W.x() && p.y() >= box.min_W.y() &&
           p.y() <= box.max_W.y();
  });
}

// Boxes are labeled with their height range in the top view when there are at most this many.
constexpr std::size_t kLabelAllBoxes = 12;

// One geometric view (axes a, b of the world frame); `top` labels the boxes' heights.
void DrawView(std::ostringstream& svg, const PlotData& data, const Panel& panel, int a, int b,
              const std::string& id, bool top) {
  panel.ClipStart(svg, id);
  if (data.workspace) {
    const geometry::Box& w = *data.workspace;
    panel.Rect(svg, w.min_W[a], w.min_W[b], w.max_W[a], w.max_W[b],
               "fill='none' stroke='#212529' stroke-width='1.5' stroke-dasharray='8 4'");
  }
  for (const geometry::Box& box : data.inflated) {
    panel.Rect(svg, box.min_W[a], box.min_W[b], box.max_W[a], box.max_W[b],
               "fill='none' stroke='#adb5bd' stroke-dasharray='4 3'");
  }
  const std::vector<Eigen::Vector3d>& path = data.flown.empty() ? data.executed : data.flown;
  for (const geometry::Box& box : data.obstacles) {
    panel.Rect(svg, box.min_W[a], box.min_W[b], box.max_W[a], box.max_W[b],
               std::string("fill='") + kBoxColor + "' fill-opacity='0.45' stroke='#495057'");
    if (top && (data.obstacles.size() <= kLabelAllBoxes || CrossesFootprint(path, box))) {
      svg << "<text x='" << Number(panel.X(box.min_W[a]) + 3) << "' y='"
          << Number(panel.Y(box.max_W[b]) + 12) << "' font-size='10' fill='#212529'>z "
          << Short(box.min_W.z()) << "&#8211;" << Short(box.max_W.z()) << " m</text>\n";
    }
  }
  panel.Polyline(svg, Project(data.guide, a, b),
                 std::string("stroke='") + kGuideColor + "' stroke-width='2'");
  panel.Dots(svg, Project(data.guide, a, b), 2.5, kGuideColor);
  panel.Polyline(svg, Project(path, a, b),
                 std::string("stroke='") + kExecutedColor + "' stroke-width='2.5'");
  panel.Dots(svg, Project(data.executed, a, b), 3, kExecutedColor);
  // On top, thin: each step's plan starts on the trajectory and would be hidden under it.
  for (const std::vector<Eigen::Vector3d>& plan : data.predicted) {
    panel.Polyline(svg, Project(plan, a, b),
                   std::string("stroke='") + kPredictedColor +
                       "' stroke-width='1.2' stroke-opacity='0.8' stroke-dasharray='4 3'");
  }
  panel.Dots(svg, {Eigen::Vector2d(data.start[a], data.start[b])}, 6, "#212529");
  panel.Dots(svg, {Eigen::Vector2d(data.goal[a], data.goal[b])}, 6, "#c92a2a");
  svg << "</g>\n";
}

}  // namespace

std::string RenderSvg(const PlotData& data) {
  // The views show what matters: the start, the goal, the boxes and the paths,
  // not the (often huge) workspace.
  Eigen::Vector3d lo = data.start.cwiseMin(data.goal);
  Eigen::Vector3d hi = data.start.cwiseMax(data.goal);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const geometry::Box& box : data.obstacles) {
    grow(box.min_W);
    grow(box.max_W);
  }
  for (const Eigen::Vector3d& p : data.guide) grow(p);
  for (const Eigen::Vector3d& p : data.executed) grow(p);
  for (const Eigen::Vector3d& p : data.flown) grow(p);
  for (const auto& plan : data.predicted) {
    for (const Eigen::Vector3d& p : plan) grow(p);
  }
  const Eigen::Vector3d pad = ((hi - lo) * 0.06).cwiseMax(Eigen::Vector3d::Constant(1.0));
  if (data.workspace) {
    // Nothing lies outside the workspace, so the views stop just past it; a face
    // near what is drawn (a low ceiling) is brought into view.
    const geometry::Box& w = *data.workspace;
    for (int axis = 0; axis < 3; ++axis) {
      const double near = 0.3 * (hi[axis] - lo[axis]) + pad[axis];
      if (w.min_W[axis] >= lo[axis] - near) lo[axis] = std::min(lo[axis], w.min_W[axis]);
      if (w.max_W[axis] <= hi[axis] + near) hi[axis] = std::max(hi[axis], w.max_W[axis]);
    }
    lo = (lo - pad).cwiseMax(w.min_W - pad);
    hi = (hi + pad).cwiseMin(w.max_W + pad);
  } else {
    lo -= pad;
    hi += pad;
  }

  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << kHeight
      << "' viewBox='0 0 " << kWidth << " " << kHeight
      << "' font-family='Helvetica, Arial, sans-serif'>\n"
      << "<rect width='100%' height='100%' fill='#f8f9fa'/>\n"
      << "<text x='" << kWidth / 2 << "' y='26' font-size='18' font-weight='bold' "
      << "text-anchor='middle'>" << Escape(data.title) << "</text>\n";

  const Panel top(70, 70, 500, 420, lo.x(), hi.x(), lo.y(), hi.y(), true);
  top.Frame(svg, "Top view (x-y)", "x [m]", "y [m]");
  DrawView(svg, data, top, 0, 1, "top", /*top=*/true);
  const Panel side(670, 70, 500, 420, lo.x(), hi.x(), lo.z(), hi.z(), true);
  side.Frame(svg, "Side view (x-z)", "x [m]", "z [m]");
  DrawView(svg, data, side, 0, 2, "side", /*top=*/false);

  // Legend.
  const double ly = 540;
  const struct {
    const char* label;
    const char* color;
    const char* dash;
  } entries[] = {{data.flown.empty() ? "executed (samples, chords)" : "executed (samples, flown)",
                  kExecutedColor, ""},
                 {"guide path (OMPL)", kGuideColor, ""},
                 {"predicted plans", kPredictedColor, "4 3"},
                 {"obstacle", kBoxColor, ""},
                 {"workspace", "#212529", "8 4"}};
  double lx = 80;
  for (const auto& e : entries) {
    svg << "<line x1='" << lx << "' y1='" << ly << "' x2='" << lx + 28 << "' y2='" << ly
        << "' stroke='" << e.color << "' stroke-width='"
        << (std::string(e.label) == "obstacle" ? 8 : 2) << "' stroke-dasharray='" << e.dash
        << "'/>\n<text x='" << lx + 34 << "' y='" << ly + 4 << "' font-size='12'>" << e.label
        << "</text>\n";
    lx += std::string(e.label).size() > 20 ? 215 : 160;
  }
  svg << "<circle cx='" << lx + 6 << "' cy='" << ly << "' r='6' fill='#212529'/><text x='"
      << lx + 16 << "' y='" << ly + 4 << "' font-size='12'>start</text>\n"
      << "<circle cx='" << lx + 76 << "' cy='" << ly << "' r='6' fill='#c92a2a'/><text x='"
      << lx + 86 << "' y='" << ly + 4 << "' font-size='12'>goal</text>\n";

  // The inputs over time, as held by the zero-order hold, with their limits.
  const int num_inputs = static_cast<int>(data.input_names.size());
  const double panel_width = (kWidth - 100 - 60 * (num_inputs - 1)) / std::max(1, num_inputs);
  const double steps = std::max<double>(1.0, static_cast<double>(data.inputs.size()));
  for (int i = 0; i < num_inputs; ++i) {
    double u_lo = data.input_lower.size() > i ? data.input_lower[i] : -1.0;
    double u_hi = data.input_upper.size() > i ? data.input_upper[i] : 1.0;
    double v_lo = std::numeric_limits<double>::infinity();
    double v_hi = -v_lo;
    for (const Eigen::VectorXd& u : data.inputs) {
      v_lo = std::min(v_lo, u[i]);
      v_hi = std::max(v_hi, u[i]);
    }
    // Show the limits when they are near the signal; otherwise mark them on the frame only.
    double b_lo = std::isfinite(v_lo) ? v_lo : u_lo;
    double b_hi = std::isfinite(v_hi) ? v_hi : u_hi;
    const bool show_limits = (u_hi - u_lo) <= 4.0 * std::max(1e-9, b_hi - b_lo);
    if (show_limits) {
      b_lo = std::min(b_lo, u_lo);
      b_hi = std::max(b_hi, u_hi);
    }
    const double span = std::max(1e-6, b_hi - b_lo);
    b_lo -= 0.08 * span;
    b_hi += 0.08 * span;
    const double left = 80 + i * (panel_width + 60);
    const Panel panel(left, 620, panel_width, 290, 0.0, steps * data.sample_time_s, b_lo, b_hi,
                      false);
    const std::string name = i < num_inputs ? data.input_names[i] : "u";
    panel.Frame(svg, name, "t [s]", "input [model units]");
    std::vector<Eigen::Vector2d> stairs;
    for (std::size_t k = 0; k < data.inputs.size(); ++k) {
      const double t = static_cast<double>(k) * data.sample_time_s;
      stairs.emplace_back(t, data.inputs[k][i]);
      stairs.emplace_back(t + data.sample_time_s, data.inputs[k][i]);
    }
    panel.Polyline(svg, stairs, std::string("stroke='") + kExecutedColor + "' stroke-width='2'");
    if (show_limits) {
      for (const double limit : {u_lo, u_hi}) {
        panel.Polyline(svg, {{0.0, limit}, {steps * data.sample_time_s, limit}},
                       "stroke='#c92a2a' stroke-width='1.5' stroke-dasharray='6 4'");
      }
    }
    svg << "<text x='" << left + panel_width - 4 << "' y='" << 620 + 14
        << "' font-size='11' text-anchor='end' fill='#c92a2a'>limits [" << Number(u_lo) << ", "
        << Number(u_hi) << "]" << (show_limits ? "" : " (off scale)") << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

namespace {

constexpr double kGapFloor = 1e-6;  // gap 0 (proven) is drawn here on the log scale
constexpr const char* kSeriesColors[] = {"#1864ab", "#2b8a3e", "#f08c00",
                                         "#c92a2a", "#862e9c", "#495057"};

}  // namespace

std::string RenderAnytimeSvg(const std::string& title, const std::vector<AnytimeSeries>& series) {
  constexpr double kChartWidth = 1100;
  constexpr double kChartHeight = 520;
  double max_first = 1.0, max_steps = 1.0, max_qps = 1.0;
  for (const AnytimeSeries& one : series) {
    for (const Eigen::Vector2d& p : one.first_step_gap) max_first = std::max(max_first, p.x());
    max_steps = std::max(max_steps, static_cast<double>(one.qp_solves_per_step.size()));
    for (const int q : one.qp_solves_per_step) max_qps = std::max(max_qps, static_cast<double>(q));
  }
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kChartWidth << "' height='"
      << kChartHeight << "' viewBox='0 0 " << kChartWidth << " " << kChartHeight
      << "' font-family='Helvetica, Arial, sans-serif'>\n"
      << "<rect width='100%' height='100%' fill='#f8f9fa'/>\n"
      << "<text x='" << kChartWidth / 2 << "' y='26' font-size='18' font-weight='bold' "
      << "text-anchor='middle'>" << Escape(title) << "</text>\n";
  const Panel gap(80, 70, 440, 360, 0.0, max_first + 1.0, std::log10(kGapFloor), 0.5, false);
  gap.Frame(svg, "first step: relative gap", "QP solves", "log10 gap (-6: proven or below)");
  const Panel work(620, 70, 440, 360, 0.0, max_steps, 0.0, max_qps + 1.0, false);
  work.Frame(svg, "QP solves per step", "step", "QP solves");
  for (std::size_t s = 0; s < series.size(); ++s) {
    const AnytimeSeries& one = series[s];
    const std::string color = kSeriesColors[s % (sizeof(kSeriesColors) / sizeof(*kSeriesColors))];
    const std::string style = "stroke='" + color + "' stroke-width='" + (s == 0 ? "3" : "2") + "'";
    // The gap holds until the next event: a staircase.
    std::vector<Eigen::Vector2d> stairs;
    for (const Eigen::Vector2d& p : one.first_step_gap) {
      const double y = std::log10(std::max(p.y(), kGapFloor));
      if (!stairs.empty()) stairs.emplace_back(p.x(), stairs.back().y());
      stairs.emplace_back(p.x(), y);
    }
    gap.Polyline(svg, stairs, style);
    gap.Dots(svg, stairs, 3.0, color);
    std::vector<Eigen::Vector2d> per_step;
    for (std::size_t k = 0; k < one.qp_solves_per_step.size(); ++k) {
      per_step.emplace_back(static_cast<double>(k), one.qp_solves_per_step[k]);
    }
    work.Polyline(svg, per_step, style);
    const double legend_y = 492 + 18 * static_cast<double>(s / 3);
    const double legend_x = 80 + 340 * static_cast<double>(s % 3);
    svg << "<line x1='" << legend_x << "' y1='" << legend_y << "' x2='" << legend_x + 30 << "' y2='"
        << legend_y << "' " << style << "/>\n"
        << "<text x='" << legend_x + 38 << "' y='" << legend_y + 4 << "' font-size='13'>"
        << Escape(one.name) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace hmpc::tools
