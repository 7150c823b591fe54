#include "bt/script.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace trolleybot::bt {

namespace {

enum class Tok { kEnd, kNumber, kString, kIdent, kOp, kLParen, kRParen, kSemicolon, kQuestion, kColon };

struct Token {
  Tok kind;
  std::string text;
  int column;
};

std::vector<Token> lex(const std::string& s) {
  std::vector<Token> out;
  size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    const int col = static_cast<int>(i) + 1;
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      size_t j = i;
      if (c == '0' && j + 1 < s.size() && (s[j + 1] == 'x' || s[j + 1] == 'X')) {
        j += 2;
        while (j < s.size() && std::isxdigit(static_cast<unsigned char>(s[j]))) ++j;
      } else {
        while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
        if (j < s.size() && s[j] == '.' && !(j + 1 < s.size() && s[j + 1] == '.')) {
          ++j;
          while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
        }
        if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
          size_t k = j + 1;
          if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
          if (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) {
            j = k;
            while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
          }
        }
      }
      if (j < s.size() && (std::isalpha(static_cast<unsigned char>(s[j])) || s[j] == '_'))
        throw ScriptError("malformed number", col);
      out.push_back({Tok::kNumber, s.substr(i, j - i), col});
      i = j;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == '@') {
      size_t j = i + 1;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_' || s[j] == '.')) {
        if (s[j] == '.' && j + 1 < s.size() && s[j + 1] == '.') break;  // '..' operator
        ++j;
      }
      out.push_back({Tok::kIdent, s.substr(i, j - i), col});
      i = j;
      continue;
    }
    if (c == '\'') {
      const size_t j = s.find('\'', i + 1);
      if (j == std::string::npos) throw ScriptError("unterminated string", col);
      out.push_back({Tok::kString, s.substr(i + 1, j - i - 1), col});
      i = j + 1;
      continue;
    }
    static const char* kOps[] = {":=", "+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||", "..",
                                 "=",  "+",  "-",  "*",  "/",  "<",  ">",  "!",  "&",  "|",  "^",  "~"};
    bool matched = false;
    for (const char* op : kOps) {
      const size_t n = std::char_traits<char>::length(op);
      if (s.compare(i, n, op) == 0) {
        out.push_back({Tok::kOp, op, col});
        i += n;
        matched = true;
        break;
      }
    }
    if (matched) continue;
    if (c == '(')
      out.push_back({Tok::kLParen, "(", col});
    else if (c == ')')
      out.push_back({Tok::kRParen, ")", col});
    else if (c == ';')
      out.push_back({Tok::kSemicolon, ";", col});
    else if (c == '?')
      out.push_back({Tok::kQuestion, "?", col});
    else if (c == ':')
      out.push_back({Tok::kColon, ":", col});
    else
      throw ScriptError(std::string("unexpected character '") + c + "'", col);
    ++i;
  }
  out.push_back({Tok::kEnd, "", static_cast<int>(s.size()) + 1});
  return out;
}

}  // namespace

struct Script::Node {
  enum class Kind { kLiteral, kVar, kUnary, kBinary, kAssign, kTernary };
  Kind kind;
  Any literal;
  std::string name;  // variable, or the operator
  std::shared_ptr<const Node> a, b, c;
  int column = 0;
  int depth = 1;  ///< of the subtree rooted here (bounded: evaluation recurses)
};

namespace {

using NodePtr = std::shared_ptr<const Script::Node>;

class Parser {
 public:
  explicit Parser(std::vector<Token> toks) : t_(std::move(toks)) {}

  std::vector<NodePtr> statements() {
    std::vector<NodePtr> out;
    while (peek().kind != Tok::kEnd) {
      if (peek().kind == Tok::kSemicolon) {
        ++p_;
        continue;
      }
      out.push_back(statement());
      if (peek().kind != Tok::kSemicolon && peek().kind != Tok::kEnd)
        throw ScriptError("expected ';' or the end of the script, got '" + peek().text + "'", peek().column);
    }
    return out;
  }

 private:
  const Token& peek(int k = 0) const { return t_[std::min(p_ + k, t_.size() - 1)]; }
  bool isOp(const char* op, int k = 0) const { return peek(k).kind == Tok::kOp && peek(k).text == op; }

  /// Bounds the parser's recursion (nested parentheses, `!!!...`): deeper
  /// input is an error, not a stack overflow.
  class Nesting {
   public:
    Nesting(Parser& p, int column) : p_(p) {
      if (++p_.nesting_ > kMaxScriptDepth)
        throw ScriptError("the script nests deeper than " + std::to_string(kMaxScriptDepth) + " levels", column);
    }
    ~Nesting() { --p_.nesting_; }

   private:
    Parser& p_;
  };

  NodePtr make(Script::Node::Kind kind, std::string name, NodePtr a, NodePtr b, int col, NodePtr c = nullptr) {
    int depth = 0;
    for (const NodePtr* child : {&a, &b, &c})
      if (*child) depth = std::max(depth, (*child)->depth);
    // A long chain like 1+1+1+... is parsed by a loop but evaluated (and
    // destroyed) recursively: bound the tree's depth too.
    if (depth + 1 > kMaxScriptDepth)
      throw ScriptError("the expression nests deeper than " + std::to_string(kMaxScriptDepth) + " levels", col);
    auto n = std::make_shared<Script::Node>();
    n->depth = depth + 1;
    n->kind = kind;
    n->name = std::move(name);
    n->a = std::move(a);
    n->b = std::move(b);
    n->c = std::move(c);
    n->column = col;
    return n;
  }

  NodePtr statement() {
    if (peek().kind == Tok::kIdent && peek(1).kind == Tok::kOp) {
      const std::string op = peek(1).text;
      if (op == ":=" || op == "=" || op == "+=" || op == "-=" || op == "*=" || op == "/=") {
        const Token id = peek();
        p_ += 2;
        NodePtr value = expr();
        auto n = std::make_shared<Script::Node>();
        n->depth = value->depth + 1;
        n->kind = Script::Node::Kind::kAssign;
        n->name = op;
        n->literal = Any(id.text);
        n->a = value;
        n->column = id.column;
        return n;
      }
    }
    return expr();
  }

  NodePtr expr() {
    const Nesting guard(*this, peek().column);
    NodePtr cond = logicOr();
    if (peek().kind == Tok::kQuestion) {
      const int col = peek().column;
      ++p_;
      NodePtr yes = expr();
      if (peek().kind != Tok::kColon) throw ScriptError("expected ':' in the ternary operator", peek().column);
      ++p_;
      NodePtr no = expr();
      return make(Script::Node::Kind::kTernary, "?", cond, yes, col, no);
    }
    return cond;
  }

  template <typename Next>
  NodePtr binaryLevel(std::initializer_list<const char*> ops, Next next) {
    NodePtr left = (this->*next)();
    for (;;) {
      const char* found = nullptr;
      for (const char* op : ops)
        if (isOp(op) || (peek().kind == Tok::kIdent && ((std::string(op) == "&&" && peek().text == "and") ||
                                                        (std::string(op) == "||" && peek().text == "or"))))
          found = op;
      if (!found) return left;
      const int col = peek().column;
      ++p_;
      NodePtr right = (this->*next)();
      left = make(Script::Node::Kind::kBinary, found, left, right, col);
    }
  }

  NodePtr logicOr() { return binaryLevel({"||"}, &Parser::logicAnd); }
  NodePtr logicAnd() { return binaryLevel({"&&"}, &Parser::bitOr); }
  NodePtr bitOr() { return binaryLevel({"|"}, &Parser::bitXor); }
  NodePtr bitXor() { return binaryLevel({"^"}, &Parser::bitAnd); }
  NodePtr bitAnd() { return binaryLevel({"&"}, &Parser::comparison); }
  NodePtr comparison() {
    // Chained comparisons: a < b < c means (a < b) && (b < c).
    NodePtr left = additive();
    NodePtr result;
    for (;;) {
      const char* found = nullptr;
      for (const char* op : {"==", "!=", "<=", ">=", "<", ">"})
        if (isOp(op)) found = op;
      if (!found) return result ? result : left;
      const int col = peek().column;
      ++p_;
      NodePtr right = additive();
      NodePtr cmp = make(Script::Node::Kind::kBinary, found, left, right, col);
      result = result ? make(Script::Node::Kind::kBinary, "&&", result, cmp, col) : cmp;
      left = right;
    }
  }
  NodePtr additive() { return binaryLevel({"+", "-", ".."}, &Parser::multiplicative); }
  NodePtr multiplicative() { return binaryLevel({"*", "/"}, &Parser::unary); }
  NodePtr unary() {
    if (isOp("-") || isOp("!") || isOp("~")) {
      const Token op = peek();
      const Nesting guard(*this, op.column);
      ++p_;
      return make(Script::Node::Kind::kUnary, op.text, unary(), nullptr, op.column);
    }
    return primary();
  }
  NodePtr primary() {
    const Token tok = peek();
    auto lit = [&](Any v) {
      auto n = std::make_shared<Script::Node>();
      n->kind = Script::Node::Kind::kLiteral;
      n->literal = std::move(v);
      n->column = tok.column;
      ++p_;
      return n;
    };
    switch (tok.kind) {
      case Tok::kNumber: {
        try {
          if (tok.text.size() > 2 && (tok.text[1] == 'x' || tok.text[1] == 'X'))
            return lit(Any(static_cast<int64_t>(std::stoll(tok.text, nullptr, 16))));
          if (tok.text.find_first_of(".eE") != std::string::npos) return lit(Any(std::stod(tok.text)));
          return lit(Any(static_cast<int64_t>(std::stoll(tok.text))));
        } catch (const std::logic_error&) {  // out_of_range, invalid_argument
          throw ScriptError("the number '" + tok.text + "' is out of range", tok.column);
        }
      }
      case Tok::kString: return lit(Any(tok.text));
      case Tok::kIdent: {
        if (tok.text == "true") return lit(Any(true));
        if (tok.text == "false") return lit(Any(false));
        auto n = std::make_shared<Script::Node>();
        n->kind = Script::Node::Kind::kVar;
        n->name = tok.text;
        n->column = tok.column;
        ++p_;
        return n;
      }
      case Tok::kLParen: {
        ++p_;
        NodePtr e = expr();
        if (peek().kind != Tok::kRParen) throw ScriptError("expected ')'", peek().column);
        ++p_;
        return e;
      }
      case Tok::kEnd: throw ScriptError("unexpected end of script", tok.column);
      default: throw ScriptError("unexpected '" + tok.text + "'", tok.column);
    }
  }

  std::vector<Token> t_;
  size_t p_ = 0;
  int nesting_ = 0;
};

/// A number for arithmetic: numbers as they are, numeric strings parsed.
bool asNumber(const Any& v, Any* out) {
  if (v.isNumber()) {
    *out = v.kind() == Any::Kind::kBool ? Any(static_cast<int64_t>(v.truthy())) : v;
    return true;
  }
  if (v.isString()) {
    const std::string s = v.toString();
    char* end = nullptr;
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (!s.empty() && *end == '\0') {
      *out = Any(static_cast<int64_t>(i));
      return true;
    }
    const double d = std::strtod(s.c_str(), &end);
    if (!s.empty() && *end == '\0') {
      *out = Any(d);
      return true;
    }
  }
  return false;
}

Any arithmetic(const std::string& op, const Any& x, const Any& y) {
  Any a, b;
  if (!asNumber(x, &a) || !asNumber(y, &b)) {
    throw RuntimeError("operator " + op + " needs numbers, got '" + x.toString() + "' and '" + y.toString() + "'");
  }
  const bool ints = a.kind() == Any::Kind::kInt && b.kind() == Any::Kind::kInt;
  if (op == "&" || op == "|" || op == "^") {
    // As BT.CPP v4: bitwise operators take integral values (a double such as
    // 4.0 counts), everything else is computed in doubles.
    if (!ints && (a.toDouble() != std::floor(a.toDouble()) || b.toDouble() != std::floor(b.toDouble())))
      throw RuntimeError("bitwise operator " + op + " needs integers");
    const int64_t p = a.toInt(), q = b.toInt();
    if (op == "&") return Any(p & q);
    if (op == "|") return Any(p | q);
    return Any(p ^ q);
  }
  // BT.CPP v4 computes arithmetic in doubles: 8 / 2 is 4.0, 1 / 0 is inf.
  const double p = a.toDouble(), q = b.toDouble();
  if (op == "+") return Any(p + q);
  if (op == "-") return Any(p - q);
  if (op == "*") return Any(p * q);
  if (op == "/") return Any(p / q);
  throw RuntimeError("unknown operator " + op);
}

template <typename T>
bool ordered(const std::string& op, const T& p, const T& q) {
  if (op == "==") return p == q;
  if (op == "!=") return p != q;
  if (op == "<") return p < q;
  if (op == "<=") return p <= q;
  if (op == ">") return p > q;
  return p >= q;
}

bool compare(const std::string& op, const Any& x, const Any& y) {
  Any a, b;
  const bool numeric = (x.isNumber() || y.isNumber())
                           ? (asNumber(x, &a) && asNumber(y, &b))
                           : (!x.isString() || !y.isString()) && asNumber(x, &a) && asNumber(y, &b);
  if (numeric) return ordered(op, a.toDouble(), b.toDouble());
  if ((x.isNumber() && y.isString()) || (x.isString() && y.isNumber())) {
    if (op == "==") return false;
    if (op == "!=") return true;
    throw RuntimeError("cannot compare '" + x.toString() + "' with '" + y.toString() + "'");
  }
  return ordered(op, x.toString(), y.toString());
}

Any eval(const Script::Node& n, Blackboard& bb, const ScriptingEnums* enums) {
  using K = Script::Node::Kind;
  switch (n.kind) {
    case K::kLiteral: return n.literal;
    case K::kVar: {
      if (enums) {
        auto it = enums->find(n.name);
        if (it != enums->end()) return Any(it->second);
      }
      auto v = bb.get(n.name);
      if (!v) throw RuntimeError("variable '" + n.name + "' not found on the blackboard");
      return *v;
    }
    case K::kUnary: {
      const Any v = eval(*n.a, bb, enums);
      if (n.name == "!") return Any(!v.truthy());
      Any num;
      if (!asNumber(v, &num)) throw RuntimeError("operator " + n.name + " needs a number, got '" + v.toString() + "'");
      if (n.name == "-") return num.kind() == Any::Kind::kInt ? Any(-num.toInt()) : Any(-num.toDouble());
      return Any(~num.toInt());
    }
    case K::kBinary: {
      if (n.name == "&&") return Any(eval(*n.a, bb, enums).truthy() && eval(*n.b, bb, enums).truthy());
      if (n.name == "||") return Any(eval(*n.a, bb, enums).truthy() || eval(*n.b, bb, enums).truthy());
      const Any x = eval(*n.a, bb, enums), y = eval(*n.b, bb, enums);
      if (n.name == "..") return Any(x.toString() + y.toString());
      if (n.name == "==" || n.name == "!=" || n.name == "<" || n.name == "<=" || n.name == ">" || n.name == ">=")
        return Any(compare(n.name, x, y));
      return arithmetic(n.name, x, y);
    }
    case K::kTernary: return eval(*n.a, bb, enums).truthy() ? eval(*n.b, bb, enums) : eval(*n.c, bb, enums);
    case K::kAssign: {
      const std::string key = n.literal.toString();
      if (enums && enums->count(key)) throw RuntimeError("cannot assign to the enum '" + key + "'");
      Any value = eval(*n.a, bb, enums);
      if (n.name == ":=") {
        bb.set(key, value);
        return value;
      }
      auto old = bb.get(key);
      if (!old) {
        throw RuntimeError("the blackboard entry '" + key + "' does not exist yet; use ':=' to create it");
      }
      if (n.name == "=") {
        bb.set(key, value);
        return value;
      }
      const std::string op = n.name.substr(0, 1);
      Any probe;
      const bool strings = op == "+" && old->isString() && value.isString() && !asNumber(*old, &probe);
      Any result = strings ? Any(old->toString() + value.toString()) : arithmetic(op, *old, value);
      bb.set(key, result);
      return result;
    }
  }
  return {};
}

}  // namespace

Script Script::parse(const std::string& source) {
  Script s;
  s.source_ = source;
  Parser parser(lex(source));
  s.statements_ = parser.statements();
  return s;
}

std::vector<std::string> Script::createdKeys() const {
  std::vector<std::string> out;
  for (const auto& st : statements_)
    if (st->kind == Node::Kind::kAssign && st->name == ":=") out.push_back(st->literal.toString());
  return out;
}

namespace {
void collectNames(const Script::Node& n, std::vector<std::string>* out) {
  if (n.kind == Script::Node::Kind::kVar) out->push_back(n.name);
  if (n.kind == Script::Node::Kind::kAssign) out->push_back(n.literal.toString());
  for (const NodePtr* child : {&n.a, &n.b, &n.c})
    if (*child) collectNames(**child, out);
}
}  // namespace

std::vector<std::string> Script::names() const {
  std::vector<std::string> out;
  for (const auto& st : statements_) collectNames(*st, &out);
  return out;
}

Any Script::evaluate(Blackboard& bb, const ScriptingEnums* enums) const {
  Any last;
  for (const auto& st : statements_) last = eval(*st, bb, enums);
  return last;
}

}  // namespace trolleybot::bt
