#include "mjcf.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "reldyn/core/error.hpp"

namespace reldyn::sim::mjcf {

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.10g", v);
  return b;
}

std::string fmt(const Vector3& v) { return fmt(v.x()) + " " + fmt(v.y()) + " " + fmt(v.z()); }

XMLElement* add(XMLDocument& doc, XMLElement* parent, const char* tag, Attributes attributes) {
  XMLElement* e = doc.NewElement(tag);
  for (const auto& [k, v] : attributes) e->SetAttribute(k, v.c_str());
  parent->InsertEndChild(e);
  return e;
}

XMLElement* child(XMLDocument& doc, XMLElement* parent, const char* tag, bool front) {
  XMLElement* e = parent->FirstChildElement(tag);
  if (!e) {
    e = doc.NewElement(tag);
    if (front) {
      parent->InsertFirstChild(e);
    } else {
      parent->InsertEndChild(e);
    }
  }
  return e;
}

XMLElement* find_body(XMLElement* root, const std::string& name) {
  for (XMLElement* b = root->FirstChildElement("body"); b; b = b->NextSiblingElement("body")) {
    if (b->Attribute("name") && name == b->Attribute("name")) return b;
    if (XMLElement* f = find_body(b, name)) return f;
  }
  return nullptr;
}

void for_each(XMLElement* root, const char* tag, const std::function<void(XMLElement*)>& fn) {
  for (XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::string(e->Name()) == tag) fn(e);
    for_each(e, tag, fn);
  }
}

TempFile::TempFile(const std::string& suffix, const std::string& text) {
  char name[] = "/tmp/reldyn_plant_XXXXXX";
  const int fd = mkstemp(name);
  if (fd < 0) throw Error("cannot create a temporary file in /tmp");
  close(fd);
  std::remove(name);
  path = std::string(name) + suffix;
  std::ofstream out(path);
  out << text;
  if (!out) throw Error("cannot write the temporary file '" + path + "'");
}

TempFile::~TempFile() { std::remove(path.c_str()); }

}  // namespace reldyn::sim::mjcf
