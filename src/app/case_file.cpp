#include "app/case_file.hpp"

#include <yaml.h>

#include <cstdio>
#include <vector>

namespace delassus {

static std::map<std::string, CaseFileInfo> &checked() {
  static std::map<std::string, CaseFileInfo> m;
  return m;
}

const std::map<std::string, CaseFileInfo> &CaseFilesChecked() { return checked(); }

std::string CaseFileWhere(const std::string &option) {
  for (auto &[path, info] : checked()) {
    auto it = info.option_line.find(option);
    if (it != info.option_line.end()) return path + ":" + std::to_string(it->second);
  }
  return "";
}

namespace {

std::string at(const std::string &path, const yaml_mark_t &m) {
  return path + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// Walks a mapping whose values are scalars, sequences of scalars or nested mappings (PETSc
// joins nested keys with '_'), recording each option's line.
std::string walk(yaml_document_t *doc, yaml_node_t *node, const std::string &prefix, const std::string &path,
                 CaseFileInfo *info) {
  if (node->type != YAML_MAPPING_NODE)
    return at(path, node->start_mark) + ": expected a mapping of option names to values";
  for (yaml_node_pair_t *p = node->data.mapping.pairs.start; p < node->data.mapping.pairs.top; p++) {
    yaml_node_t *k = yaml_document_get_node(doc, p->key), *v = yaml_document_get_node(doc, p->value);
    if (k->type != YAML_SCALAR_NODE) return at(path, k->start_mark) + ": an option name must be a plain word";
    std::string key((const char *)k->data.scalar.value, k->data.scalar.length);
    if (!key.empty() && key[0] == '-') key.erase(0, 1);
    const std::string name = prefix.empty() ? key : prefix + "_" + key;
    if (v->type == YAML_MAPPING_NODE) {
      if (std::string e = walk(doc, v, name, path, info); !e.empty()) return e;
    } else if (v->type == YAML_SEQUENCE_NODE) {
      for (yaml_node_item_t *it = v->data.sequence.items.start; it < v->data.sequence.items.top; it++)
        if (yaml_document_get_node(doc, *it)->type != YAML_SCALAR_NODE)
          return at(path, v->start_mark) + ": option '" + name + "' must be a value or a list of values";
      info->option_line[name] = (int)k->start_mark.line + 1;
    } else {
      info->option_line[name] = (int)k->start_mark.line + 1;
    }
  }
  return "";
}

} // namespace

std::string CaseFileCheck(const std::string &path, CaseFileInfo *info) {
  info->path = path;
  info->option_line.clear();
  FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) return "cannot open case file '" + path + "' (no such file or not readable)";
  yaml_parser_t parser;
  yaml_document_t doc;
  yaml_parser_initialize(&parser);
  yaml_parser_set_input_file(&parser, f);
  std::string err;
  if (!yaml_parser_load(&parser, &doc)) {
    err = at(path, parser.problem_mark) + ": malformed YAML: " + (parser.problem ? parser.problem : "parse error");
    if (parser.context) err += std::string(" (") + parser.context + ")";
  } else {
    yaml_node_t *root = yaml_document_get_root_node(&doc);
    if (!root) err = path + ": the case file is empty";
    else err = walk(&doc, root, "", path, info);
    yaml_document_delete(&doc);
  }
  yaml_parser_delete(&parser);
  std::fclose(f);
  if (err.empty()) checked()[path] = *info;
  return err;
}

} // namespace delassus
