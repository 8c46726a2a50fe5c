// Small helpers to edit an MJCF document (tinyxml2), shared by the scene builders.
#pragma once

#include <tinyxml2.h>

#include <functional>
#include <initializer_list>
#include <string>
#include <utility>

#include "reldyn/core/types.hpp"

namespace reldyn::sim::mjcf {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using Attributes = std::initializer_list<std::pair<const char*, std::string>>;

std::string fmt(double v);          // "%.10g"
std::string fmt(const Vector3& v);  // "x y z"

// A new child element with attributes.
XMLElement* add(XMLDocument& doc, XMLElement* parent, const char* tag, Attributes attributes);
// The first child of that name, created (at the front or the end) if missing.
XMLElement* child(XMLDocument& doc, XMLElement* parent, const char* tag, bool front = false);
// The body of that name anywhere below `root`, or null.
XMLElement* find_body(XMLElement* root, const std::string& name);
// Calls fn on every element of that tag below `root`.
void for_each(XMLElement* root, const char* tag, const std::function<void(XMLElement*)>& fn);

// A temporary file holding `text`, removed on destruction (MuJoCo 2.2 loads models from files).
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& suffix, const std::string& text = "");
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
};

}  // namespace reldyn::sim::mjcf
