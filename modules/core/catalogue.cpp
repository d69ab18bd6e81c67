#include "core/catalogue.h"

#include <CLI/CLI.hpp>

#include "core/check.h"
#include "core/error.h"

namespace nytr {

namespace {

std::string join(const std::vector<Catalogue>& cs, std::string Catalogue::*field, const std::string& sep) {
  std::string s;
  for (const Catalogue& c : cs) s += (s.empty() ? "" : sep) + c.*field;
  return s;
}

}  // namespace

CatalogueOptions::CatalogueOptions(CLI::App& app, std::vector<Catalogue> catalogues)
    : catalogues_(std::move(catalogues)) {
  NYTR_CHECK(!catalogues_.empty());
  app.add_option("--list", list_, "List things and exit: " + join(catalogues_, &Catalogue::kind, " | "));
  app.add_option("--describe", describe_,
                 "Print the manual of " + join(catalogues_, &Catalogue::noun, " or ") + " and exit");
}

bool CatalogueOptions::print(std::FILE* out) const {
  if (!list_.empty()) {
    for (const Catalogue& c : catalogues_)
      if (c.kind == list_) {
        std::fputs(c.list().c_str(), out);
        return true;
      }
    throw UsageError("--list takes " + join(catalogues_, &Catalogue::kind, " or "));
  }
  if (!describe_.empty()) {
    const Catalogue* which = &catalogues_.front();
    for (const Catalogue& c : catalogues_)
      if (c.has(describe_)) {
        which = &c;
        break;
      }
    std::fputs(which->describe(describe_).c_str(), out);
    return true;
  }
  return false;
}

}  // namespace nytr
