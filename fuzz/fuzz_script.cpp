// libFuzzer target: the BT scripting language's parser (bt/script.h) and
// one evaluation of what it parsed on an empty blackboard.
#include <cstdint>
#include <string>

#include "bt/basic_types.h"
#include "bt/blackboard.h"
#include "bt/script.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source(reinterpret_cast<const char*>(data), size);
  try {
    trolleybot::bt::Script script = trolleybot::bt::Script::parse(source);
    auto bb = trolleybot::bt::Blackboard::create();
    try {
      script.evaluate(*bb, nullptr);
    } catch (const trolleybot::bt::RuntimeError&) {  // a missing variable, a type mismatch, division by zero
    }
  } catch (const trolleybot::bt::ScriptError&) {
  }
  return 0;
}
