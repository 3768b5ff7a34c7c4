#include "eq/dataset/rlds_images.hpp"

#include <algorithm>
#include <utility>

#include "eq/error.hpp"

namespace eq::dataset {

tensorflow::BytesList& rlds_image_list(tensorflow::Example& example, const std::string& key,
                                       const std::string& where) {
  auto& features = *example.mutable_features()->mutable_feature();
  auto found = features.find(key);
  if (found == features.end()) {
    std::vector<std::string> names;
    for (const auto& [name, feature] : features) {
      if (feature.has_bytes_list())
        names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    std::string text;
    for (std::size_t i = 0; i < names.size(); ++i)
      text += (i ? ", " : "") + quote(names[i]);
    throw Error(where + " has no feature " + quote(key) +
                (names.empty() ? "; it holds no bytes feature" : "; its bytes features: " + text));
  }
  if (!found->second.has_bytes_list())
    throw Error(where + " feature " + quote(key) + " is not a bytes list of encoded images");
  return *found->second.mutable_bytes_list();
}

RldsImageSource::RldsImageSource(std::vector<std::string> shards, std::string key, int every)
    : m_shards(std::move(shards)), m_key(std::move(key)), m_every(std::max(every, 1)) {}

bool RldsImageSource::next(std::string& encoded, std::string& label) {
  while (m_step >= m_steps) {
    std::optional<std::string> data;
    while (!(m_reader && (data = m_reader->next()))) {
      if (m_shard_index >= m_shards.size())
        return false;
      m_reader = std::make_unique<TfRecordReader>(m_shards[m_shard_index++]);
    }
    m_where = m_reader->where();
    if (!m_episode.ParseFromString(*data))
      throw Error(m_where + " is not a tf.train.Example");
    m_list = &rlds_image_list(m_episode, m_key, m_where);
    m_steps = m_list->value_size();
    m_step = 0;
  }
  label = m_where + " step " + std::to_string(m_step) + " " + quote(m_key);
  // Moved out: the record is not needed again.
  encoded = std::move(*m_list->mutable_value(m_step));
  if (encoded.empty())
    throw Error(label + " is an empty image");
  m_step += m_every;
  return true;
}

}  // namespace eq::dataset
