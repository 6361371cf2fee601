#include "runtime/topics.h"

namespace sbw {

const char* topic_kind_name(TopicKind kind) {
  return dispatch_topic(kind, [](auto sample) { return TopicTraits<decltype(sample)>::type_name; });
}

}  // namespace sbw
