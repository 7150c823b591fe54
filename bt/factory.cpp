#include "bt/factory.h"

#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <typeindex>

#include "common/text.h"
#include "common/yaml_node.h"  // closestMatch

namespace trolleybot::bt {

void registerBuiltinNodes(BehaviorTreeFactory& factory);

TreeLoadError::TreeLoadError(const std::string& f, int l, const std::string& p, const std::string& what)
    : std::runtime_error((l > 0 ? f + ":" + std::to_string(l) : f) + (p.empty() ? "" : ": " + p) + ": " + what),
      file(f),
      line(l),
      node_path(p),
      defects{std::runtime_error::what()} {}

namespace {
std::string joinDefects(const std::vector<TreeLoadError>& all) {
  if (all.empty()) throw LogicError("a TreeLoadError needs at least one defect");
  std::string out;
  for (const auto& d : all) out += (out.empty() ? "" : "\n") + std::string(d.what());
  return out;
}
}  // namespace

TreeLoadError::TreeLoadError(const std::vector<TreeLoadError>& all)
    : std::runtime_error(joinDefects(all)), file(all[0].file), line(all[0].line), node_path(all[0].node_path) {
  for (const auto& d : all) defects.push_back(d.what());
}

Tree::Tree() : context_(std::make_unique<TreeContext>()) {}
Tree::~Tree() {
  // Nodes refer to the context and to each other: destroy them first.
  nodes_.clear();
}
Tree::Tree(Tree&&) noexcept = default;
Tree& Tree::operator=(Tree&&) noexcept = default;

NodeStatus Tree::tickOnce() {
  if (!root_) throw LogicError("empty tree");
  try {
    const NodeStatus s = root_->executeTick();
    // As BT.CPP's tickRoot: a completed root is reset for the next run.
    if (isStatusCompleted(s)) root_->resetStatus();
    return s;
  } catch (...) {
    haltTree();
    throw;
  }
}

void Tree::haltTree() {
  if (!root_) return;
  root_->haltNode();
  // In case a node did not propagate the halt to its children.
  for (auto& n : nodes_)
    if (n->status() == NodeStatus::RUNNING) n->haltNode();
  for (auto& n : nodes_) n->resetStatus();
}

void Tree::subscribe(TreeContext::Observer observer) { context_->observers.push_back(std::move(observer)); }

namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

const std::map<std::string, PreCond> kPre{{"_failureIf", PreCond::kFailureIf},
                                          {"_successIf", PreCond::kSuccessIf},
                                          {"_skipIf", PreCond::kSkipIf},
                                          {"_while", PreCond::kWhile}};
const std::map<std::string, PostCond> kPost{{"_onSuccess", PostCond::kOnSuccess},
                                            {"_onFailure", PostCond::kOnFailure},
                                            {"_post", PostCond::kPost},
                                            {"_onHalted", PostCond::kOnHalted}};

/// TinyXML2's error, in our words (its own text names enum values and IDs).
std::string xmlProblem(const XMLDocument& doc) {
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT: return "the document is empty";
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT: return "a closing tag does not match the element it closes";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT: return "a malformed or unclosed element";
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE: return "a malformed attribute (name=\"value\" expected)";
    case tinyxml2::XML_ERROR_PARSING_TEXT: return "malformed text (an unescaped '<' or '&'?)";
    case tinyxml2::XML_ERROR_PARSING_CDATA: return "a malformed CDATA section";
    case tinyxml2::XML_ERROR_PARSING_COMMENT: return "a malformed comment";
    case tinyxml2::XML_ERROR_PARSING_DECLARATION: return "a malformed <?xml ...?> declaration";
    case tinyxml2::XML_ERROR_PARSING_UNKNOWN: return "a malformed <!...> construct";
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED: return "elements nest too deeply";
    default: return "the text is not well-formed XML";
  }
}

struct TreeDef {
  const XMLElement* element;
  std::string file;
};

}  // namespace

struct BehaviorTreeFactory::Impl {
  explicit Impl(const BehaviorTreeFactory& f) : factory(f) {}
  const BehaviorTreeFactory& factory;
  std::vector<std::unique_ptr<XMLDocument>> docs;
  std::map<std::string, TreeDef> trees;
  std::string main_from_xml;
  Tree* tree = nullptr;
  uint16_t next_uid = 1;
  std::map<const TreeNode*, std::pair<std::string, int>> where;  ///< each node's file and line

  [[noreturn]] void fail(const std::string& file, const XMLElement* e, const std::string& path,
                         const std::string& what) {
    throw TreeLoadError(file, e ? e->GetLineNum() : 0, path, what);
  }

  void loadDocument(const std::string& text, const std::string& source, const std::string& base_dir,
                    std::vector<std::string>& stack, bool is_main) {
    auto doc = std::make_unique<XMLDocument>();
    if (doc->Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
      throw TreeLoadError(source, doc->ErrorLineNum(), "", "XML syntax error: " + xmlProblem(*doc));
    }
    const XMLElement* root = doc->RootElement();
    if (!root || std::string(root->Name()) != "root") fail(source, root, "", "the document element must be <root>");
    if (const char* fmt = root->Attribute("BTCPP_format")) {
      if (std::string(fmt) != "4")
        fail(source, root, "", std::string("BTCPP_format=\"") + fmt + "\" is not supported; expected \"4\"");
    }
    if (is_main) {
      if (const char* m = root->Attribute("main_tree_to_execute")) main_from_xml = m;
    }
    for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (tag == "include") {
        const char* p = e->Attribute("path");
        if (!p) fail(source, e, "", "<include> needs a path attribute");
        if (e->Attribute("ros_pkg")) fail(source, e, "", "<include ros_pkg=...> is not supported; give a path");
        std::filesystem::path inc(p);
        if (inc.is_relative()) inc = std::filesystem::path(base_dir) / inc;
        std::error_code ec;
        const auto canonical = std::filesystem::weakly_canonical(inc, ec).string();
        if (static_cast<int>(stack.size()) > kMaxIncludeDepth)
          fail(source, e, "", "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
        if (std::find(stack.begin(), stack.end(), canonical) != stack.end()) {
          std::string chain;
          for (const auto& s : stack) chain += s + " -> ";
          fail(source, e, "", "include cycle: " + chain + canonical);
        }
        std::ifstream f(inc);
        if (!f || std::filesystem::is_directory(inc, ec))
          fail(source, e, "", "cannot read included file '" + inc.string() + "'");
        std::stringstream ss;
        ss << f.rdbuf();
        stack.push_back(canonical);
        loadDocument(ss.str(), inc.string(), inc.parent_path().string(), stack, false);
        stack.pop_back();
      } else if (tag == "BehaviorTree") {
        const char* id = e->Attribute("ID");
        if (!id) fail(source, e, "", "<BehaviorTree> needs an ID attribute");
        if (trees.count(id)) fail(source, e, "", std::string("BehaviorTree '") + id + "' is defined twice");
        int children = 0;
        for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) ++children;
        if (children != 1)
          fail(source, e, id, "a <BehaviorTree> must have exactly one child, it has " + std::to_string(children));
        trees[id] = {e, source};
      } else if (tag == "TreeNodesModel") {
        continue;  // palette for Groot; the factory knows the real models
      } else {
        fail(source, e, "",
             "unexpected <" + tag + "> under <root>; expected <BehaviorTree>, <include> or <TreeNodesModel>");
      }
    }
    docs.push_back(std::move(doc));
  }

  std::vector<std::string> knownIds() const {
    std::vector<std::string> ids;
    for (const auto& kv : factory.manifests_) ids.push_back(kv.first);
    ids.push_back("SubTree");
    return ids;
  }

  Script parseScript(const std::string& text, const std::string& attr, const std::string& file, const XMLElement* e,
                     const std::string& path) {
    try {
      return Script::parse(text);
    } catch (const ScriptError& err) {
      fail(file, e, path,
           "script in '" + attr + "' at column " + std::to_string(err.column) + ": " + err.what() + " (in \"" + text +
               "\")");
    }
  }

  /// A pre- or post-condition attribute (_skipIf, _onSuccess, ...): parsed
  /// into `cfg`; false for any other attribute.
  bool conditionAttribute(const std::string& key, const std::string& value, const std::string& file,
                          const XMLElement* e, const std::string& path, NodeConfig* cfg) {
    if (auto pre = kPre.find(key); pre != kPre.end()) {
      cfg->pre[static_cast<size_t>(pre->second)] = parseScript(value, key, file, e, path);
      return true;
    }
    if (auto post = kPost.find(key); post != kPost.end()) {
      cfg->post[static_cast<size_t>(post->second)] = parseScript(value, key, file, e, path);
      return true;
    }
    return false;
  }

  /// What an element instantiates: its node ID, instance name and path.
  struct Element {
    std::string tag, id, name, path;
    bool explicit_form = false;  ///< <Action ID="..."> rather than <ID>
  };

  Element describe(const XMLElement* e, const std::string& file, const std::string& parent_path) {
    Element el;
    el.tag = e->Name();
    el.id = el.tag;
    el.explicit_form = el.tag == "Action" || el.tag == "Condition" || el.tag == "Control" || el.tag == "Decorator";
    if (el.explicit_form) {
      const char* a = e->Attribute("ID");
      if (!a) fail(file, e, parent_path, "<" + el.tag + "> needs an ID attribute");
      el.id = a;
    }
    const char* name_attr = e->Attribute("name");
    // A SubTree instance is named after the tree it instantiates.
    const char* sub_attr = el.id == "SubTree" ? e->Attribute("ID") : nullptr;
    el.name = name_attr ? name_attr : (sub_attr ? sub_attr : el.id);
    el.path = parent_path.empty() ? el.name : parent_path + "/" + el.name;
    return el;
  }

  static int countChildren(const XMLElement* e) {
    int n = 0;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) ++n;
    return n;
  }

  /// The tree's own copy of a node type's ports, which its nodes point to.
  const PortsList* ownedPorts(const NodeManifest& m) {
    auto& owned = tree->manifests_[m.id];
    if (!owned) owned = std::make_shared<const PortsList>(m.ports);
    return owned.get();
  }

  /// Builds the node for element `e` and its children; returns it.
  TreeNode* build(const XMLElement* e, const std::string& file, const std::string& parent_path,
                  const Blackboard::Ptr& bb, std::vector<std::string>& subtree_stack, int depth) {
    const Element el = describe(e, file, parent_path);
    if (depth > kMaxTreeDepth)
      fail(file, e, el.path, "the tree nests deeper than " + std::to_string(kMaxTreeDepth) + " levels");
    NodeConfig cfg;
    cfg.blackboard = bb;
    cfg.context = tree->context_.get();
    cfg.path = el.path;
    cfg.uid = next_uid++;
    if (el.id == "SubTree") return buildSubTree(e, el, file, bb, std::move(cfg), subtree_stack, depth);

    const NodeManifest& m = manifestOf(e, el, file);
    cfg.registration_id = el.id;
    cfg.manifest = ownedPorts(m);
    std::map<std::string, std::string> attrs = readPorts(e, el, m, file, &cfg);
    const int children = countChildren(e);
    checkChildren(e, el, m, file, children);
    if (m.load_check) {
      std::string why;
      try {
        why = m.load_check(cfg, children);
      } catch (const std::exception& ex) {
        why = ex.what();
      }
      if (!why.empty()) fail(file, e, el.path, why);
    }
    TreeNode* raw = instantiate(e, el, file, cfg, std::move(attrs));
    where[raw] = {file, e->GetLineNum()};
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      TreeNode* child = build(c, file, el.path, bb, subtree_stack, depth + 1);
      if (auto* ctrl = dynamic_cast<ControlNode*>(raw))
        ctrl->addChild(child);
      else if (auto* deco = dynamic_cast<DecoratorNode*>(raw))
        deco->setChild(child);
    }
    return raw;
  }

  TreeNode* buildSubTree(const XMLElement* e, const Element& el, const std::string& file, const Blackboard::Ptr& bb,
                         NodeConfig cfg, std::vector<std::string>& subtree_stack, int depth) {
    const char* sub = e->Attribute("ID");
    if (!sub) fail(file, e, el.path, "<SubTree> needs an ID attribute");
    const std::string sub_id = sub;
    auto def = trees.find(sub_id);
    if (def == trees.end()) {
      std::vector<std::string> ids;
      for (const auto& kv : trees) ids.push_back(kv.first);
      const std::string guess = closestMatch(sub_id, ids);
      fail(file, e, el.path,
           "unknown SubTree '" + sub_id + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
    }
    if (std::find(subtree_stack.begin(), subtree_stack.end(), sub_id) != subtree_stack.end()) {
      std::string chain;
      for (const auto& s : subtree_stack) chain += s + " -> ";
      fail(file, e, el.path, "recursive SubTree: " + chain + sub_id);
    }
    if (e->FirstChildElement()) fail(file, e, el.path, "<SubTree> must not have children");
    auto child_bb = Blackboard::create(bb);
    tree->blackboards_.push_back(child_bb);
    cfg.registration_id = "SubTree";
    std::map<std::string, std::string> attrs;
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string key = a->Name(), value = a->Value();
      attrs[key] = value;
      if (key == "ID" || key == "name" || key == "_uid" || key == "_fullpath") continue;
      if (key == "_autoremap") {
        try {
          child_bb->enableAutoRemapping(convertFromString<bool>(value));
        } catch (const std::exception& ex) {
          fail(file, e, el.path, std::string("_autoremap: ") + ex.what());
        }
        continue;
      }
      if (conditionAttribute(key, value, file, e, el.path, &cfg)) continue;
      if (!key.empty() && key[0] == '_') fail(file, e, el.path, "unknown attribute '" + key + "'");
      if (auto k = blackboardKey(value, key))
        child_bb->addSubtreeRemapping(key, *k);
      else
        child_bb->set(key, Any(value));  // a literal on a SubTree port
    }
    auto node = std::make_unique<SubTreeNode>(el.name, cfg);
    SubTreeNode* raw = node.get();
    raw->setSubtreeID(sub_id);
    tree->nodes_.push_back(std::move(node));
    tree->attributes_[raw] = attrs;
    where[raw] = {file, e->GetLineNum()};
    subtree_stack.push_back(sub_id);
    const XMLElement* sub_root = def->second.element->FirstChildElement();
    raw->setChild(build(sub_root, def->second.file, el.path, child_bb, subtree_stack, depth + 1));
    subtree_stack.pop_back();
    return raw;
  }

  const NodeManifest& manifestOf(const XMLElement* e, const Element& el, const std::string& file) {
    auto mit = factory.manifests_.find(el.id);
    if (mit == factory.manifests_.end()) {
      const std::string guess = closestMatch(el.id, knownIds());
      fail(file, e, el.path,
           "unknown node type '" + el.id + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
    }
    const NodeManifest& m = mit->second;
    if (el.explicit_form) {
      const bool ok = (el.tag == "Action" && m.type == NodeType::ACTION) ||
                      (el.tag == "Condition" && m.type == NodeType::CONDITION) ||
                      (el.tag == "Control" && m.type == NodeType::CONTROL) ||
                      (el.tag == "Decorator" && m.type == NodeType::DECORATOR);
      if (!ok)
        fail(file, e, el.path, "'" + el.id + "' is " + withArticle(toStr(m.type)) + ", not " + withArticle(el.tag));
    }
    return m;
  }

  /// The element's attributes: pre/post conditions and ports, each checked
  /// against the manifest (unknown ports, outputs that are not "{key}",
  /// literals that do not convert, required ports missing). Returns the
  /// attributes as written.
  std::map<std::string, std::string> readPorts(const XMLElement* e, const Element& el, const NodeManifest& m,
                                               const std::string& file, NodeConfig* cfg) {
    std::map<std::string, std::string> attrs;
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string key = a->Name(), value = a->Value();
      attrs[key] = value;
      if (key == "name" || (el.explicit_form && key == "ID") || key == "_uid" || key == "_fullpath") continue;
      if (conditionAttribute(key, value, file, e, el.path, cfg)) continue;
      auto port = m.ports.find(key);
      if (port == m.ports.end()) {
        std::vector<std::string> names;
        std::string list;
        for (const auto& p : m.ports) {
          names.push_back(p.first);
          list += (list.empty() ? "" : ", ") + p.first;
        }
        const std::string guess = closestMatch(key, names);
        fail(file, e, el.path,
             "'" + el.id + "' has no port '" + key + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                 (list.empty() ? "; it has no ports" : "; its ports: " + list));
      }
      const PortInfo& info = port->second;
      if (!blackboardKey(value, key)) {
        if (info.direction == PortDirection::OUTPUT)
          fail(file, e, el.path,
               "output port '" + key + "' must name a blackboard entry, like \"{" + key + "}\", got \"" + value + "\"");
        if (info.parse) {
          try {
            // Integer ports also accept registered enum names.
            if (!(tree->context_->enums.count(value) &&
                  (info.type == typeid(int) || info.type == typeid(int64_t) || info.type == typeid(unsigned))))
              info.parse(value);
          } catch (const std::exception& ex) {
            fail(file, e, el.path, "port '" + key + "' expects " + info.type_name + ": " + ex.what());
          }
        }
        const std::string why = checkAllowedValue(info, value);
        if (!why.empty()) fail(file, e, el.path, "port '" + key + "': " + why);
      }
      cfg->ports[key] = value;
    }
    for (const auto& [pname, info] : m.ports) {
      if (info.direction != PortDirection::OUTPUT && !info.default_value && !cfg->ports.count(pname))
        fail(file, e, el.path, "missing required port '" + pname + "' of " + el.id);
    }
    return attrs;
  }

  void checkChildren(const XMLElement* e, const Element& el, const NodeManifest& m, const std::string& file,
                     int children) {
    if (children >= m.min_children && (m.max_children < 0 || children <= m.max_children)) return;
    const std::string expected = m.max_children < 0 ? "at least " + std::to_string(m.min_children)
                                 : m.min_children == m.max_children
                                     ? std::to_string(m.min_children)
                                     : std::to_string(m.min_children) + " to " + std::to_string(m.max_children);
    fail(file, e, el.path,
         "'" + el.id + "' needs " + expected + " child" + (expected == "1" ? "" : "ren") + ", it has " +
             std::to_string(children));
  }

  TreeNode* instantiate(const XMLElement* e, const Element& el, const std::string& file, const NodeConfig& cfg,
                        std::map<std::string, std::string> attrs) {
    std::unique_ptr<TreeNode> node;
    try {
      node = factory.builders_.at(el.id)(el.name, cfg);
    } catch (const ScriptError& err) {
      fail(file, e, el.path, "script at column " + std::to_string(err.column) + ": " + err.what());
    } catch (const std::exception& err) {
      fail(file, e, el.path, std::string("cannot create the node: ") + err.what());
    }
    TreeNode* raw = node.get();
    tree->nodes_.push_back(std::move(node));
    tree->attributes_[raw] = std::move(attrs);
    return raw;
  }

  // ------------------------------------------------------ data-flow check

  /// Where a key lives: a blackboard and the key there.
  using Location = std::pair<const Blackboard*, std::string>;
  struct Flow {
    std::set<Location> written;
    std::set<Location> used;      ///< every step of every named key's resolution
    std::set<std::string> names;  ///< every key named, for the messages
    /// The type an output port of a known type last wrote to a location
    /// (a script's write forgets it: scripts write what they compute).
    std::map<Location, std::type_index> types;
    /// The SubTree instance whose subtree blackboard is the key (for
    /// blaming a caller's remap, not the subtree's node).
    std::map<const Blackboard*, const SubTreeNode*> subtree_of;
    std::set<std::pair<const SubTreeNode*, std::string>> blamed;  ///< remaps reported already
    std::vector<TreeLoadError> defects;
  };

  void use(Flow& f, const Blackboard& bb, const std::string& key) const {
    for (auto& step : bb.resolutionPath(key)) f.used.insert(std::move(step));
    if (!key.empty() && key[0] != '@') f.names.insert(key);
  }
  static bool isWritten(const Flow& f, const Blackboard& bb, const std::string& key) {
    return f.written.count(bb.resolutionPath(key).back()) || bb.get(key).has_value();
  }
  void write(Flow& f, const Blackboard& bb, const std::string& key,
             std::type_index type = std::type_index(typeid(void))) const {
    use(f, bb, key);
    const Location at = bb.resolutionPath(key).back();
    f.written.insert(at);
    if (type == std::type_index(typeid(void)))
      f.types.erase(at);
    else
      f.types.insert_or_assign(at, type);
  }
  /// A script reads every name it uses that it does not create with `:=`
  /// (an enum is no entry): each must be written before it, as a port's.
  void scriptFlow(Flow& f, const Blackboard& bb, const Script& script, const TreeNode& n) const {
    const std::vector<std::string> created = script.createdKeys();
    for (const auto& name : script.names()) {
      if (tree->context_->enums.count(name)) continue;
      use(f, bb, name);
      if (std::find(created.begin(), created.end(), name) != created.end() || isWritten(f, bb, name)) continue;
      if (blameRemap(f, bb, name)) continue;
      const auto written = writtenNames(f, bb);
      const std::string guess = closestMatch(name, written);
      f.defects.push_back(defect(n, "the script reads '" + name + "', which nothing writes before it (written: " +
                                        (written.empty() ? "none" : joined(written)) +
                                        (guess.empty() ? "" : "; did you mean '" + guess + "'?") + ")"));
    }
    for (const auto& key : created) write(f, bb, key);
  }
  /// What port `port` (of `info`'s type) would get from `key` as far as the
  /// load knows it: a value of another type written by an output port or
  /// given by the caller, or a literal (a SubTree attribute) its type does
  /// not parse. "" when fine or unknown.
  std::string typeDefect(const Flow& f, const Blackboard& bb, const std::string& port, const PortInfo& info,
                         const std::string& key) const {
    if (info.type == std::type_index(typeid(void)) || info.type == std::type_index(typeid(std::string))) return "";
    const Location at = bb.resolutionPath(key).back();
    std::optional<std::type_index> have;
    if (auto t = f.types.find(at); t != f.types.end()) {
      have = t->second;
    } else if (!f.written.count(at)) {
      if (const std::optional<Any> v = bb.get(key); v && !v->empty()) {
        if (v->isString() && info.parse) {
          try {
            info.parse(std::any_cast<std::string>(v->raw()));
          } catch (const std::exception& e) {
            return "port '" + port + "' reads blackboard entry '" + key + "' = '" +
                   std::any_cast<std::string>(v->raw()) + "': " + e.what();
          }
          return "";
        }
        if (!v->isString() && !v->isNumber()) have = v->type();
      }
    }
    if (!have || *have == info.type || *have == std::type_index(typeid(std::string))) return "";
    return "port '" + port + "' expects a " + info.type_name + " but blackboard entry '" + key + "' holds a " +
           Converters::name(*have);
  }
  /// A read of an unwritten key that reaches it through SubTree remaps is
  /// the caller's: blamed on the SubTree instance that remapped it last
  /// (once per remap); true when it was.
  bool blameRemap(Flow& f, const Blackboard& bb, const std::string& key) const {
    const auto path = bb.resolutionPath(key);
    if (path.size() < 2) return false;
    const auto& [inner_bb, inner_key] = path[path.size() - 2];
    auto sub = f.subtree_of.find(inner_bb);
    if (sub == f.subtree_of.end()) return false;
    const auto& [outer_bb, outer_key] = path.back();
    if (!f.blamed.insert({sub->second, inner_key}).second) return true;
    const auto written = writtenNames(f, *outer_bb);
    const std::string guess = closestMatch(outer_key, written);
    f.defects.push_back(defect(*sub->second, "remap '" + inner_key + "' reads blackboard entry '" + outer_key +
                                                 "', which nothing writes before it (written: " +
                                                 (written.empty() ? "none" : joined(written)) +
                                                 (guess.empty() ? "" : "; did you mean '" + guess + "'?") + ")"));
    return true;
  }
  TreeLoadError defect(const TreeNode& n, const std::string& what) const {
    auto w = where.find(&n);
    return w == where.end() ? TreeLoadError("", 0, n.fullPath(), what)
                            : TreeLoadError(w->second.first, w->second.second, n.fullPath(), what);
  }

  /// The keys written so far as `bb` sees them, sorted.
  static std::vector<std::string> writtenNames(const Flow& f, const Blackboard& bb) {
    std::vector<std::string> out;
    for (const auto& name : f.names)
      if (isWritten(f, bb, name)) out.push_back(name);
    return out;
  }
  static std::string joined(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
  }

  /// Visits `n` and its descendants as a first tick reaches them: its
  /// pre-conditions, its input ports (which must find their entry written),
  /// its writes (output ports, scripts), its children, its post-conditions.
  void visit(Flow& f, const TreeNode& n) const {
    const NodeConfig& cfg = n.config();
    const Blackboard& bb = *cfg.blackboard;
    for (const auto& s : cfg.pre)
      if (s) scriptFlow(f, bb, *s, n);
    if (n.type() == NodeType::SUBTREE) {
      visitSubTree(f, static_cast<const SubTreeNode&>(n));
    } else {
      std::vector<std::string> writes;
      std::vector<std::type_index> write_types;  ///< of the output ports' writes (void: unknown)
      std::vector<Script> scripts;
      if (cfg.manifest) {
        for (const auto& [port, info] : *cfg.manifest) {
          auto it = cfg.ports.find(port);
          if (it == cfg.ports.end() && !info.default_value) continue;
          const std::string& value = it != cfg.ports.end() ? it->second : *info.default_value;
          const auto key = blackboardKey(value, port);
          if (info.names_written_key) {
            writes.push_back(key ? *key : value);
            write_types.push_back(typeid(void));
            continue;
          }
          if (!key) {
            if (info.is_script) {
              try {
                scripts.push_back(Script::parse(value));
              } catch (const ScriptError&) {  // reported by the node itself when ticked
              }
            }
            continue;
          }
          if (info.direction != PortDirection::OUTPUT) {
            use(f, bb, *key);
            if (isWritten(f, bb, *key)) {
              const std::string why = typeDefect(f, bb, port, info, *key);
              if (!why.empty()) f.defects.push_back(defect(n, why));
            } else if (!blameRemap(f, bb, *key)) {
              const auto written = writtenNames(f, bb);
              const std::string guess = closestMatch(*key, written);
              f.defects.push_back(defect(
                  n, "port '" + port + "' reads blackboard entry '" + *key +
                         "', which nothing writes before it (written: " + (written.empty() ? "none" : joined(written)) +
                         (guess.empty() ? "" : "; did you mean '" + guess + "'?") + ")"));
            }
          }
          if (info.direction != PortDirection::INPUT) {
            writes.push_back(*key);
            write_types.push_back(info.type);
          }
        }
      }
      for (const auto& s : scripts) scriptFlow(f, bb, s, n);
      for (size_t i = 0; i < writes.size(); ++i)
        write(f, bb, writes[i], i < write_types.size() ? write_types[i] : std::type_index(typeid(void)));
      if (const auto* ctrl = dynamic_cast<const ControlNode*>(&n)) {
        for (const TreeNode* c : ctrl->children()) visit(f, *c);
      } else if (const auto* deco = dynamic_cast<const DecoratorNode*>(&n)) {
        if (deco->child()) visit(f, *deco->child());
      }
    }
    for (const auto& s : cfg.post)
      if (s) scriptFlow(f, bb, *s, n);
  }

  /// The subtree, then its remaps: each must name a key the subtree uses
  /// (reported before what the subtree's nodes then miss).
  void visitSubTree(Flow& f, const SubTreeNode& n) const {
    if (!n.child()) return;
    const size_t first_inner_defect = f.defects.size();
    visit(f, *n.child());
    const Blackboard& inner = *n.child()->config().blackboard;
    if (inner.autoRemapping()) return;
    auto attrs = tree->attributes_.find(&n);
    if (attrs == tree->attributes_.end()) return;
    std::vector<std::string> keys;  // the subtree's own keys
    for (const auto& [bb, key] : f.used)
      if (bb == &inner && !key.empty() && key[0] != '@') keys.push_back(key);
    std::vector<TreeLoadError> unused;
    for (const auto& [name, value] : attrs->second) {
      if (name == "ID" || name == "name" || name.empty() || name[0] == '_') continue;
      if (f.used.count({&inner, name})) continue;
      const std::string guess = closestMatch(name, keys);
      unused.push_back(defect(n, "remap '" + name + "' is not a port of SubTree '" + n.subtreeID() + "' (" +
                                     (keys.empty() ? "it uses no blackboard entry" : "its keys: " + joined(keys)) +
                                     (guess.empty() ? "" : "; did you mean '" + guess + "'?") + ")"));
    }
    f.defects.insert(f.defects.begin() + static_cast<std::ptrdiff_t>(first_inner_defect), unused.begin(), unused.end());
  }

  /// Every data-flow defect of the built tree, in the order a tick meets them.
  std::vector<TreeLoadError> checkDataFlow() const {
    Flow f;
    for (const auto& bb : tree->blackboards_)
      for (const auto& key : bb->localKeys()) f.names.insert(key);
    for (const auto& node : tree->nodes_)
      if (node->type() == NodeType::SUBTREE) {
        const auto* sub = static_cast<const SubTreeNode*>(node.get());
        if (sub->child()) f.subtree_of[sub->child()->config().blackboard.get()] = sub;
      }
    if (tree->root_) visit(f, *tree->root_);
    return f.defects;
  }
};

BehaviorTreeFactory::BehaviorTreeFactory() {
  registerBuiltinNodes(*this);
  for (const auto& kv : manifests_) builtins_.insert(kv.first);
}

void BehaviorTreeFactory::registerBuilder(const NodeManifest& manifest, Builder builder) {
  if (manifest.id.empty() || manifest.id == "SubTree" || manifest.id == "Action" || manifest.id == "Condition" ||
      manifest.id == "Control" || manifest.id == "Decorator")
    throw LogicError("invalid node ID '" + manifest.id + "'");
  if (manifests_.count(manifest.id)) throw LogicError("node ID '" + manifest.id + "' is already registered");
  manifests_[manifest.id] = manifest;
  builders_[manifest.id] = std::move(builder);
}

namespace {
/// A leaf whose tick is a function (registerSimpleAction / Condition).
template <typename Base>
class SimpleLeaf : public Base {
 public:
  SimpleLeaf(const std::string& name, const NodeConfig& cfg, std::function<NodeStatus(TreeNode&)> fn)
      : Base(name, cfg), fn_(std::move(fn)) {}

 protected:
  NodeStatus tick() override { return fn_(*this); }

 private:
  std::function<NodeStatus(TreeNode&)> fn_;
};
using SimpleAction = SimpleLeaf<SyncActionNode>;
using SimpleCondition = SimpleLeaf<ConditionNode>;
}  // namespace

void BehaviorTreeFactory::registerSimpleAction(const std::string& id, std::function<NodeStatus(TreeNode&)> fn,
                                               PortsList ports) {
  NodeManifest m{id, NodeType::ACTION, std::move(ports), "", 0, 0, {}};
  registerBuilder(m, [fn](const std::string& name, const NodeConfig& cfg) {
    return std::unique_ptr<TreeNode>(new SimpleAction(name, cfg, fn));
  });
}

void BehaviorTreeFactory::registerSimpleCondition(const std::string& id, std::function<NodeStatus(TreeNode&)> fn,
                                                  PortsList ports) {
  NodeManifest m{id, NodeType::CONDITION, std::move(ports), "", 0, 0, {}};
  registerBuilder(m, [fn](const std::string& name, const NodeConfig& cfg) {
    return std::unique_ptr<TreeNode>(new SimpleCondition(name, cfg, fn));
  });
}

Tree BehaviorTreeFactory::createTreeFromFile(const std::string& path, const std::string& main_tree,
                                             Blackboard::Ptr blackboard, const Clock* clock) const {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw TreeLoadError(path, 0, "", "is a directory, not a tree file");
  std::ifstream f(path);
  if (!f) throw TreeLoadError(path, 0, "", "cannot read file");
  std::stringstream ss;
  ss << f.rdbuf();
  return createTreeFromText(ss.str(), main_tree, std::move(blackboard), clock, path,
                            std::filesystem::path(path).parent_path().string());
}

namespace {
const SteadyClock& steadyClock() {
  static const SteadyClock c;
  return c;
}
}  // namespace

Tree BehaviorTreeFactory::createTreeFromText(const std::string& xml, const std::string& main_tree,
                                             Blackboard::Ptr blackboard, const Clock* clock, const std::string& source,
                                             const std::string& base_dir) const {
  Tree tree;
  tree.context_->clock = clock ? clock : &steadyClock();
  tree.context_->enums = enums_;
  Impl impl(*this);
  impl.tree = &tree;
  std::vector<std::string> stack;
  std::error_code ec;
  stack.push_back(std::filesystem::weakly_canonical(source, ec).string());
  impl.loadDocument(xml, source, base_dir.empty() ? "." : base_dir, stack, true);
  std::string main = main_tree.empty() ? impl.main_from_xml : main_tree;
  if (main.empty()) {
    if (impl.trees.size() != 1) {
      throw TreeLoadError(source, 0, "",
                          impl.trees.empty()
                              ? "no <BehaviorTree> found"
                              : "several <BehaviorTree>s and no main_tree_to_execute: say which one (--tree ID)");
    }
    main = impl.trees.begin()->first;
  }
  auto def = impl.trees.find(main);
  if (def == impl.trees.end()) {
    std::vector<std::string> ids;
    for (const auto& kv : impl.trees) ids.push_back(kv.first);
    const std::string guess = closestMatch(main, ids);
    throw TreeLoadError(
        source, 0, "",
        "main tree '" + main + "' is not defined" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
  }
  tree.root_blackboard_ = blackboard ? blackboard : Blackboard::create();
  tree.blackboards_.push_back(tree.root_blackboard_);
  tree.main_tree_id_ = main;
  std::vector<std::string> subtree_stack{main};
  tree.root_ = impl.build(def->second.element->FirstChildElement(), def->second.file, main, tree.root_blackboard_,
                          subtree_stack, 1);
  const std::vector<TreeLoadError> defects = impl.checkDataFlow();
  if (!defects.empty()) throw TreeLoadError(defects);
  tree.models_xml_ = treeNodesModelXml(true);
  return tree;
}

std::string BehaviorTreeFactory::treeNodesModelXml(bool include_builtins) const {
  XMLDocument doc;
  XMLElement* root = doc.NewElement("root");
  root->SetAttribute("BTCPP_format", "4");
  doc.InsertFirstChild(root);
  XMLElement* models = doc.NewElement("TreeNodesModel");
  root->InsertEndChild(models);
  for (const auto& [id, m] : manifests_) {
    if (!include_builtins && builtins_.count(id)) continue;
    XMLElement* el = doc.NewElement(toStr(m.type));
    el->SetAttribute("ID", id.c_str());
    for (const auto& [pname, p] : m.ports) {
      XMLElement* pe = doc.NewElement(toStr(p.direction));
      pe->SetAttribute("name", pname.c_str());
      pe->SetAttribute("type", p.type_name.c_str());
      if (p.default_value) pe->SetAttribute("default", p.default_value->c_str());
      std::string text = p.description;
      if (!p.allowed_values.empty()) {
        std::string all;
        for (const auto& a : p.allowed_values) all += (all.empty() ? "" : " | ") + a;
        text += (text.empty() ? "" : " ") +
                std::string(p.allowed_list ? "(comma-separated, each one of: " : "(one of: ") + all + ")";
      }
      if (!text.empty()) pe->SetText(text.c_str());
      el->InsertEndChild(pe);
    }
    if (!m.description.empty()) {
      XMLElement* d = doc.NewElement("MetadataFields");
      XMLElement* md = doc.NewElement("Metadata");
      md->SetAttribute("description", m.description.c_str());
      d->InsertEndChild(md);
      el->InsertEndChild(d);
    }
    models->InsertEndChild(el);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::string Tree::toXml(bool with_models) const {
  XMLDocument doc;
  XMLElement* root = doc.NewElement("root");
  root->SetAttribute("BTCPP_format", "4");
  root->SetAttribute("main_tree_to_execute", main_tree_id_.c_str());
  doc.InsertFirstChild(root);
  std::vector<const SubTreeNode*> pending;
  std::function<XMLElement*(const TreeNode*)> write = [&](const TreeNode* n) {
    const bool sub = n->type() == NodeType::SUBTREE;
    XMLElement* el = doc.NewElement(sub ? "SubTree" : n->registrationID().c_str());
    auto attrs = attributes_.find(n);
    if (attrs != attributes_.end())
      for (const auto& [k, v] : attrs->second)
        if (k != "_uid" && k != "_fullpath") el->SetAttribute(k.c_str(), v.c_str());
    if (sub) {
      el->SetAttribute("ID", static_cast<const SubTreeNode*>(n)->subtreeID().c_str());
      el->SetAttribute("_fullpath", n->fullPath().c_str());
      pending.push_back(static_cast<const SubTreeNode*>(n));
    }
    el->SetAttribute("_uid", n->UID());
    if (!sub) {
      if (const auto* c = dynamic_cast<const ControlNode*>(n))
        for (const TreeNode* ch : c->children()) el->InsertEndChild(write(ch));
      if (const auto* d = dynamic_cast<const DecoratorNode*>(n))
        if (d->child()) el->InsertEndChild(write(d->child()));
    }
    return el;
  };
  XMLElement* main = doc.NewElement("BehaviorTree");
  main->SetAttribute("ID", main_tree_id_.c_str());
  main->SetAttribute("_fullpath", "");
  if (root_) main->InsertEndChild(write(root_));
  root->InsertEndChild(main);
  for (size_t i = 0; i < pending.size(); ++i) {
    const SubTreeNode* s = pending[i];
    XMLElement* bt = doc.NewElement("BehaviorTree");
    bt->SetAttribute("ID", s->subtreeID().c_str());
    bt->SetAttribute("_fullpath", s->fullPath().c_str());
    if (s->child()) bt->InsertEndChild(write(s->child()));
    root->InsertEndChild(bt);
  }
  if (with_models && !models_xml_.empty()) {
    XMLDocument models;
    models.Parse(models_xml_.c_str());
    if (const XMLElement* m =
            models.RootElement() ? models.RootElement()->FirstChildElement("TreeNodesModel") : nullptr)
      root->InsertEndChild(m->DeepClone(&doc));
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace trolleybot::bt
