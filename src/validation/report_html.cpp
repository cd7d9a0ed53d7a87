// The validation report: one self-contained HTML page. The plots are inline SVG drawn here;
// the summary table is filled by the page's script from the per-epoch and per-satellite data
// embedded in it, so a browser that renders the page shows the counts the data imply (the
// Chromium test compares them with the CSV files).
#include "gnssray/core/text.hpp"
#include "gnssray/validation/validation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gnssray {

namespace {

constexpr int kW = 760;
constexpr int kH = 300;
constexpr int kLeft = 50;
constexpr int kBottom = 36;
constexpr int kTop = 14;
constexpr int kRight = 14;

struct Axes {
  double x0, x1, y0, y1;
  double px(double x) const { return kLeft + (x - x0) / (x1 - x0) * (kW - kLeft - kRight); }
  double py(double y) const { return kH - kBottom - (y - y0) / (y1 - y0) * (kH - kBottom - kTop); }
};

std::string f1(double v) { return formatFixed(v, 1); }

void frame(std::ostringstream& s, const Axes& a, const std::string& xLabel, const std::string& yLabel, int xTicks,
           int yTicks) {
  s << "<rect x='" << kLeft << "' y='" << kTop << "' width='" << (kW - kLeft - kRight) << "' height='"
    << (kH - kTop - kBottom) << "' fill='none' stroke='#888'/>\n";
  for (int k = 0; k <= xTicks; ++k) {
    const double x = a.x0 + (a.x1 - a.x0) * k / xTicks;
    s << "<text x='" << f1(a.px(x)) << "' y='" << (kH - kBottom + 14) << "' font-size='11' text-anchor='middle'>"
      << formatFixed(x, (a.x1 - a.x0) / xTicks < 1 ? 2 : 0) << "</text>\n";
  }
  for (int k = 0; k <= yTicks; ++k) {
    const double y = a.y0 + (a.y1 - a.y0) * k / yTicks;
    s << "<text x='" << (kLeft - 4) << "' y='" << f1(a.py(y) + 4) << "' font-size='11' text-anchor='end'>"
      << formatFixed(y, 0) << "</text>\n";
  }
  s << "<text x='" << (kLeft + (kW - kLeft) / 2) << "' y='" << (kH - 4) << "' font-size='12' text-anchor='middle'>"
    << xmlEscape(xLabel) << "</text>\n"
    << "<text x='12' y='" << (kH / 2) << "' font-size='12' text-anchor='middle' transform='rotate(-90 12 " << (kH / 2)
    << ")'>" << xmlEscape(yLabel) << "</text>\n";
}

std::string countsSvg(const ValidationResult& r) {
  std::ostringstream s;
  const double t0 = r.epochs.front().time.seconds();
  const double span = std::max(r.epochs.back().time.seconds() - t0, 1.0) / 60.0;
  int maxCount = 1;
  for (const auto& e : r.epochs) {
    maxCount = std::max({maxCount, e.predicted, e.observed});
  }
  const Axes a{0.0, span, 0.0, static_cast<double>(maxCount + 1)};
  s << "<svg id='counts' xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH << "'>\n";
  frame(s, a, "minutes since " + formatIso8601Utc(r.epochs.front().time), "satellites", 6, 4);
  for (int which = 0; which < 2; ++which) {
    s << "<polyline fill='none' stroke='" << (which == 0 ? "#1f77b4" : "#ff7f0e") << "' stroke-width='1.5' points='";
    for (const auto& e : r.epochs) {
      s << f1(a.px((e.time.seconds() - t0) / 60.0)) << "," << f1(a.py(which == 0 ? e.predicted : e.observed)) << " ";
    }
    s << "'/>\n";
  }
  s << "<text x='" << (kW - 200) << "' y='28' font-size='12' fill='#1f77b4'>predicted usable</text>\n"
    << "<text x='" << (kW - 200) << "' y='44' font-size='12' fill='#ff7f0e'>observed strong</text>\n</svg>\n";
  return s.str();
}

std::string cn0Svg(const ValidationResult& r, const OpenSkyCn0* curve) {
  std::ostringstream s;
  const Axes a{0.0, 90.0, 10.0, 60.0};
  s << "<svg id='cn0' xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH << "'>\n";
  frame(s, a, "elevation (deg, from the orbits)", "C/N0 (dB-Hz)", 9, 5);
  std::size_t total = 0;
  for (const auto& e : r.epochs) {
    for (const auto& sat : e.satellites) {
      total += sat.observedCn0 ? 1 : 0;
    }
  }
  const std::size_t stride = std::max<std::size_t>(1, total / 4000); // at most ~4000 dots
  std::size_t k = 0;
  for (const auto& e : r.epochs) {
    for (const auto& sat : e.satellites) {
      if (!sat.observedCn0 || (k++ % stride) != 0) {
        continue;
      }
      const double y = std::clamp(*sat.observedCn0, a.y0, a.y1);
      s << "<circle cx='" << f1(a.px(sat.elevationDeg)) << "' cy='" << f1(a.py(y)) << "' r='1.6' fill='"
        << (sat.predictedUsable ? "#2ca02c" : "#d62728") << "' fill-opacity='0.5'/>\n";
    }
  }
  const double ty = a.py(r.options.thresholdDbHz);
  s << "<line x1='" << kLeft << "' x2='" << (kW - kRight) << "' y1='" << f1(ty) << "' y2='" << f1(ty)
    << "' stroke='#555' stroke-dasharray='4 3'/>\n";
  if (curve) {
    s << "<polyline fill='none' stroke='#000' stroke-width='2' points='";
    for (int el = 0; el <= 90; ++el) {
      s << f1(a.px(el)) << "," << f1(a.py(std::clamp((*curve)(el), a.y0, a.y1))) << " ";
    }
    s << "'/>\n";
  }
  s << "</svg>\n";
  if (stride > 1) {
    s << "<p class='note'>Every " << stride << "th of " << total << " observations drawn.</p>\n";
  }
  return s.str();
}

std::string rocSvg(const ValidationResult& r) {
  std::ostringstream s;
  constexpr int kSide = 320;
  constexpr int kPad = 40;
  const auto px = [&](double x) { return f1(kPad + x * (kSide - 2 * kPad)); };
  const auto py = [&](double y) { return f1(kSide - kPad - y * (kSide - 2 * kPad)); };
  s << "<svg id='roc' xmlns='http://www.w3.org/2000/svg' width='" << kSide << "' height='" << kSide << "'>\n"
    << "<rect x='" << kPad << "' y='" << kPad << "' width='" << (kSide - 2 * kPad) << "' height='" << (kSide - 2 * kPad)
    << "' fill='none' stroke='#888'/>\n"
    << "<line x1='" << px(0) << "' y1='" << py(0) << "' x2='" << px(1) << "' y2='" << py(1)
    << "' stroke='#bbb' stroke-dasharray='4 3'/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    s << "<text x='" << px(v) << "' y='" << (kSide - kPad + 14) << "' font-size='11' text-anchor='middle'>"
      << formatFixed(v, 2) << "</text>\n<text x='" << (kPad - 4) << "' y='" << py(v) << "' font-size='11' "
      << "text-anchor='end'>" << formatFixed(v, 2) << "</text>\n";
  }
  s << "<text x='" << (kSide / 2) << "' y='" << (kSide - 6) << "' font-size='12' text-anchor='middle'>false-positive "
    << "rate (weak called strong)</text>\n<text x='12' y='" << (kSide / 2) << "' font-size='12' text-anchor='middle' "
    << "transform='rotate(-90 12 " << (kSide / 2) << ")'>true-positive rate</text>\n";
  if (!r.classifier.roc.empty()) {
    // At most ~2000 vertices: every k-th point, always the last.
    const std::size_t stride = std::max<std::size_t>(1, r.classifier.roc.size() / 2000);
    s << "<polyline id='roc-curve' fill='none' stroke='#1f77b4' stroke-width='2' points='";
    for (std::size_t k = 0; k < r.classifier.roc.size(); ++k) {
      if (k % stride == 0 || k + 1 == r.classifier.roc.size()) {
        s << px(r.classifier.roc[k].first) << "," << py(r.classifier.roc[k].second) << " ";
      }
    }
    s << "'/>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string classifierSection(const ValidationResult& r) {
  std::ostringstream s;
  const auto mean = [](const Cn0Group& g) {
    return std::isfinite(g.meanCn0DbHz) ? formatFixed(g.meanCn0DbHz, 1) : std::string("-");
  };
  s << "<h2>The prediction as a classifier of observed strength</h2>\n<p>Score: " << xmlEscape(r.classifier.score)
    << "; observed strong (C/N0 &ge; " << f1(r.options.thresholdDbHz) << " dB-Hz): " << r.classifier.positives
    << ", weak or not tracked: " << r.classifier.negatives << ". AUC <b id='auc'></b> (drawn from the data "
    << "below); balanced accuracy of predicted usable <b id='balanced-accuracy'>"
    << (std::isfinite(r.classifier.balancedAccuracy) ? formatFixed(r.classifier.balancedAccuracy, 4) : "-")
    << "</b>. Published LOS/NLOS classifiers reach 0.83-0.85 accuracy.</p>\n"
    << rocSvg(r) << "<table id='groups'>\n<tr><th>group</th><th>satellites</th><th>tracked</th><th>mean C/N0 "
    << "(dB-Hz)</th></tr>\n";
  const auto row = [&](const std::string& name, const Cn0Group& g) {
    s << "<tr><th>" << xmlEscape(name) << "</th><td>" << g.satellites << "</td><td>" << g.tracked << "</td><td>"
      << mean(g) << "</td></tr>\n";
  };
  row("predicted usable", r.predictedUsableGroup);
  row("predicted not usable", r.predictedBlockedGroup);
  for (const auto& [path, g] : r.byPath) {
    row(path, g);
  }
  s << "</table>\n";
  return s.str();
}

} // namespace

std::string renderValidationHtml(const ValidationResult& r, const OpenSkyCn0* curve) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>gnssray validation: " << xmlEscape(r.source)
    << "</title>\n<style>body{font-family:sans-serif;margin:1.5em;max-width:820px}table{border-collapse:collapse}"
       "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}.note{color:#555;font-size:90%}</style>\n"
       "</head><body>\n<h1>Predicted against observed</h1>\n<p>Observations <b>"
    << xmlEscape(r.source) << "</b>; model <b>" << xmlEscape(r.model) << "</b>; systems " << xmlEscape(r.systems)
    << "; receiver mask " << f1(r.options.maskDeg) << " deg; observed strong at C/N0 &ge; "
    << f1(r.options.thresholdDbHz) << " dB-Hz.</p>\n"
    << "<h2>Count agreement per epoch</h2>\n<table id='summary'>\n"
       "<tr><th>epochs</th><td id='n-epochs'></td><th>NASA study</th></tr>\n"
       "<tr><th>exact</th><td id='share-exact'></td><td>60 %</td></tr>\n"
       "<tr><th>within &plusmn;1</th><td id='share-within-1'></td><td></td></tr>\n"
       "<tr><th>within &plusmn;2</th><td id='share-within-2'></td><td></td></tr>\n"
       "<tr><th>within &plusmn;4</th><td id='share-within-4'></td><td>95 %</td></tr>\n</table>\n"
       "<h2>Per satellite and epoch</h2>\n<table id='confusion'>\n"
       "<tr><th></th><th>observed strong</th><th>observed weak or not tracked</th></tr>\n"
       "<tr><th>predicted usable</th><td id='usable-strong'></td><td id='usable-weak'></td></tr>\n"
       "<tr><th>predicted not usable</th><td id='blocked-strong'></td><td id='blocked-weak'></td></tr>\n</table>\n"
    << "<p class='note'>Tracked satellites below the horizon by the orbits: " << r.trackedBelowHorizon
    << "; between the horizon and the mask: " << r.trackedBelowMask << "; not in the orbits: " << r.trackedNotInOrbits
    << ". C/N0 residuals (observed - predicted): " << r.residualCount << " values";
  if (r.residualCount > 0) {
    s << ", mean " << formatFixed(r.residualMeanDb, 2) << " dB, RMS " << formatFixed(r.residualRmsDb, 2) << " dB";
  }
  s << ".</p>\n"
    << classifierSection(r) << "<h2>Counts over time</h2>\n"
    << countsSvg(r) << "<h2>C/N0 against elevation</h2>\n"
    << "<p class='note'>Green: predicted usable; red: predicted not usable; dashed: threshold"
    << (curve ? "; black: the model's open-sky curve" : "") << ".</p>\n"
    << cn0Svg(r, curve);
  // The data behind the tables: [predicted, observed] per epoch, [usable, strong] per satellite.
  s << "<script id='data' type='application/json'>{\"epochs\":[";
  bool first = true;
  for (const auto& e : r.epochs) {
    s << (first ? "" : ",") << "[" << e.predicted << "," << e.observed << "]";
    first = false;
  }
  s << "],\"sats\":[";
  first = true;
  for (const auto& e : r.epochs) {
    for (const auto& sat : e.satellites) {
      s << (first ? "" : ",") << "[" << (sat.predictedUsable ? 1 : 0) << "," << (sat.observedStrong ? 1 : 0) << "]";
      first = false;
    }
  }
  // [score, strong] per satellite: the page computes the AUC it shows from these.
  s << "],\"scores\":[";
  first = true;
  const bool cn0 = r.classifier.score == "predicted C/N0";
  const bool probability = r.classifier.score == "predicted probability";
  for (const auto& e : r.epochs) {
    for (const auto& sat : e.satellites) {
      s << (first ? "" : ",") << "["
        << (cn0           ? formatFixed(sat.predictedCn0, 6)
            : probability ? formatFixed(sat.probability, 9)
                          : std::string(sat.predictedUsable ? "1" : "0"))
        << "," << (sat.observedStrong ? 1 : 0) << "]";
      first = false;
    }
  }
  s << "]}</script>\n"
       "<script>\n"
       "(function(){\n"
       "  var d = JSON.parse(document.getElementById('data').textContent);\n"
       "  var n = d.epochs.length, w = [0, 0, 0, 0];\n"
       "  d.epochs.forEach(function(e){ var a = Math.abs(e[1] - e[0]);\n"
       "    if (a == 0) w[0]++; if (a <= 1) w[1]++; if (a <= 2) w[2]++; if (a <= 4) w[3]++; });\n"
       "  function pct(k){ return (100 * w[k] / n).toFixed(1) + ' %'; }\n"
       "  function set(id, v){ document.getElementById(id).textContent = v; }\n"
       "  set('n-epochs', n); set('share-exact', pct(0)); set('share-within-1', pct(1));\n"
       "  set('share-within-2', pct(2)); set('share-within-4', pct(3));\n"
       "  var c = {us: 0, uw: 0, bs: 0, bw: 0};\n"
       "  d.sats.forEach(function(s){ c[(s[0] ? 'u' : 'b') + (s[1] ? 's' : 'w')]++; });\n"
       "  set('usable-strong', c.us); set('usable-weak', c.uw); set('blocked-strong', c.bs); set('blocked-weak', "
       "c.bw);\n"
       "  var sc = d.scores.slice().sort(function(a, b){ return b[0] - a[0]; });\n"
       "  var P = 0, N = 0; sc.forEach(function(x){ if (x[1]) P++; else N++; });\n"
       "  var tp = 0, fp = 0, area = 0, x0 = 0, y0 = 0;\n"
       "  for (var i = 0; i < sc.length;) { var j = i;\n"
       "    while (j < sc.length && sc[j][0] == sc[i][0]) { if (sc[j][1]) tp++; else fp++; j++; }\n"
       "    var x1 = fp / N, y1 = tp / P; area += (x1 - x0) * (y0 + y1) / 2; x0 = x1; y0 = y1; i = j; }\n"
       "  set('auc', P && N ? area.toFixed(4) : '-');\n"
       "  document.body.setAttribute('data-rendered', 'yes');\n"
       "})();\n"
       "</script>\n</body></html>\n";
  return s.str();
}

} // namespace gnssray
