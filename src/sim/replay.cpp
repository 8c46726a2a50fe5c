// replay_data.js (docs/replay.md, format version 1), written by hand: a few megabytes of numbers
// at a fixed precision each, which a JSON library would print at full precision.
#include "reldyn/sim/replay.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "files/durable_file.hpp"

namespace reldyn::sim {

namespace {

class Out {
 public:
  explicit Out(std::size_t reserve) { s_.reserve(reserve); }
  Out& raw(const char* text) {
    s_ += text;
    return *this;
  }
  Out& raw(const std::string& text) {
    s_ += text;
    return *this;
  }
  // A JSON string.
  Out& str(const std::string& text) {
    s_ += '"';
    for (const char c : text) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char u[8];
        std::snprintf(u, sizeof(u), "\\u%04x", c);
        s_ += u;
      } else {
        s_ += c;
      }
    }
    s_ += '"';
    return *this;
  }
  // A number with `decimals` decimals, trailing zeros dropped; null if not finite.
  Out& fixed(double v, int decimals) {
    if (!std::isfinite(v)) return raw("null");
    char b[64];
    int n = std::snprintf(b, sizeof(b), "%.*f", decimals, v);
    if (std::memchr(b, '.', static_cast<std::size_t>(n))) {
      while (n > 0 && b[n - 1] == '0') --n;
      if (n > 0 && b[n - 1] == '.') --n;
    }
    b[n] = 0;
    s_ += (std::strcmp(b, "-0") == 0) ? "0" : b;
    return *this;
  }
  // Five significant digits (plots).
  Out& sig(double v) {
    if (!std::isfinite(v)) return raw("null");
    char b[64];
    std::snprintf(b, sizeof(b), "%.5g", v);
    s_ += (std::strcmp(b, "-0") == 0) ? "0" : b;
    return *this;
  }
  template <typename Array>
  Out& fixed_list(const Array& a, int decimals) {
    s_ += '[';
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (i) s_ += ',';
      fixed(a[i], decimals);
    }
    s_ += ']';
    return *this;
  }
  // A flat array of items of `width` numbers, entry k of each with decimals[k].
  Out& items(const std::vector<double>& a, int width, const int* decimals) {
    s_ += '[';
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (i) s_ += ',';
      fixed(a[i], decimals[i % static_cast<std::size_t>(width)]);
    }
    s_ += ']';
    return *this;
  }
  std::string& text() { return s_; }

 private:
  std::string s_;
};

constexpr int kPose[7] = {5, 5, 5, 5, 5, 5, 5};       // m and quaternions: 10 µm, 1e-5
constexpr int kForce[6] = {5, 5, 5, 3, 3, 3};         // point (m), force (N)
constexpr int kContact[1] = {0};

std::string hex(const std::array<double, 3>& c) {
  char b[8];
  std::snprintf(b, sizeof(b), "#%02x%02x%02x", static_cast<int>(std::lround(255 * c[0])), static_cast<int>(std::lround(255 * c[1])),
                static_cast<int>(std::lround(255 * c[2])));
  return b;
}

bool same_colour(const std::array<double, 4>& rgba, const std::array<double, 3>& c) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(rgba[static_cast<std::size_t>(i)] - c[static_cast<std::size_t>(i)]) > 1e-3) return false;
  }
  return true;
}

void arm(Out& o, const char* key, const std::string& label, const std::array<double, 3>& colour, const SceneTip& tip) {
  o.str(key).raw(":{\"label\":").str(label).raw(",\"color\":").str(hex(colour)).raw(",\"tip\":{\"body\":");
  o.raw(std::to_string(tip.body)).raw(",\"pos\":").fixed_list(tip.pos, 6).raw(",\"quat\":").fixed_list(tip.quat, 6).raw("}}");
}

void bodies(Out& o, const SceneGeometry& g) {
  o.raw("\"bodies\":[");
  for (std::size_t b = 0; b < g.bodies.size(); ++b) {
    const SceneBody& body = g.bodies[b];
    o.raw(b ? ",\n" : "\n").raw("{\"name\":").str(body.name).raw(",\"arm\":");
    if (body.arm) {
      o.str(std::string(1, body.arm));
    } else {
      o.raw("null");
    }
    if (!body.moving) o.raw(",\"pose\":").fixed_list(body.pose, 6);
    o.raw(",\"geoms\":[");
    for (std::size_t k = 0; k < body.geoms.size(); ++k) {
      const SceneGeom& geom = body.geoms[k];
      o.raw(k ? "," : "").raw("{\"type\":").str(geom.type).raw(",\"size\":").fixed_list(geom.size, 6);
      o.raw(",\"pos\":").fixed_list(geom.pos, 6).raw(",\"quat\":").fixed_list(geom.quat, 6);
      o.raw(",\"rgba\":").fixed_list(geom.rgba, 3);
      const std::array<double, 3>& colour = body.arm == 'A' ? kArmColorA : kArmColorB;
      if (geom.tool) {
        o.raw(",\"role\":\"tool\"");
      } else if (body.arm && !same_colour(geom.rgba, colour)) {
        o.raw(",\"role\":\"own_color\"");
      }
      o.raw("}");
    }
    o.raw("]}");
  }
  o.raw("]");
}

}  // namespace

std::string replay_data_js(const ReplayData& d) {
  std::size_t numbers = d.poses.size() + d.desired_rel.size() + d.ft.size() + d.operator_force.size() + d.frame_t.size() * 2;
  for (const ReplayPanel& p : d.panels) numbers += p.series.size() * d.plot_t.size();
  Out o(numbers * 10 + d.plot_t.size() * 12 + 65536);
  o.raw("// reldyn replay data (docs/replay.md): open replay.html beside it\nwindow.RELDYN_REPLAY = {\"version\":1,\"title\":");
  o.str(d.title).raw(",\"source\":").str(d.source).raw(",\n\"status\":{\"ok\":");
  o.raw(d.status == 1 ? "true" : d.status == 0 ? "false" : "null").raw(",\"text\":").str(d.status_text).raw(",\"t_fail\":");
  o.fixed(d.t_fail, 6).raw("},\n\"info\":[");
  for (std::size_t i = 0; i < d.info.size(); ++i) o.raw(i ? "," : "").raw("[").str(d.info[i].first).raw(",").str(d.info[i].second).raw("]");
  o.raw("],\n\"arms\":{");
  arm(o, "A", d.label_A, kArmColorA, d.geometry.tip_A);
  o.raw(",");
  arm(o, "B", d.label_B, kArmColorB, d.geometry.tip_B);
  o.raw("},\n");
  bodies(o, d.geometry);
  o.raw(",\n\"frames\":{\"t\":").fixed_list(d.frame_t, 6).raw(",\n\"poses\":").items(d.poses, 7, kPose).raw("},\n\"overlays\":{");
  bool first = true;
  const auto overlay = [&](const char* name, const std::vector<double>& a, int width, const int* decimals) {
    if (a.empty()) return;
    o.raw(first ? "" : ",\n").str(name).raw(":").items(a, width, decimals);
    first = false;
  };
  overlay("frame3_desired_rel", d.desired_rel, 7, kPose);
  overlay("ft", d.ft, 6, kForce);
  overlay("contact", d.contact, 1, kContact);
  overlay("operator", d.operator_force, 6, kForce);
  o.raw(first ? "" : ",\n").raw("\"force_scale\":0.01},\n\"plots\":{\"t\":").fixed_list(d.plot_t, 6).raw(",\"panels\":[");
  for (std::size_t p = 0; p < d.panels.size(); ++p) {
    const ReplayPanel& panel = d.panels[p];
    o.raw(p ? ",\n" : "\n").raw("{\"title\":").str(panel.title).raw(",\"unit\":").str(panel.unit).raw(",\"series\":[");
    for (std::size_t s = 0; s < panel.series.size(); ++s) {
      const ReplayPanel::Series& series = panel.series[s];
      o.raw(s ? ",\n" : "\n").raw("{\"label\":").str(series.label);
      if (!series.color.empty()) o.raw(",\"color\":").str(series.color);
      if (series.dash) o.raw(",\"dash\":true");
      o.raw(",\"y\":[");
      for (std::size_t i = 0; i < series.y.size(); ++i) {
        if (i) o.raw(",");
        o.sig(series.y[i]);
      }
      o.raw("]}");
    }
    o.raw("]}");
  }
  o.raw("]},\n\"events\":[");
  for (std::size_t i = 0; i < d.events.size(); ++i) {
    o.raw(i ? "," : "").raw("{\"t\":").fixed(d.events[i].t, 6).raw(",\"text\":").str(d.events[i].text).raw(",\"level\":").str(d.events[i].level).raw("}");
  }
  o.raw("]};\n");
  return std::move(o.text());
}

void write_replay_data(const ReplayData& data, const std::string& path) { write_atomically(path, replay_data_js(data)); }

}  // namespace reldyn::sim
