#pragma once
// The images of an RLDS image feature, step by step: shared by eq-dataset rlds (rlds.cpp,
// which also writes them back) and eq-fit --dataset rlds (through the dataset plug-in,
// eq/plugin/dataset_abi.hpp).
//
// Each record of a TFRecord shard (tfrecord.hpp) is one episode, a tf.train.Example whose
// image feature ("steps/observation/image") is a bytes list of one encoded image (PNG or
// JPEG) per step. The images stay encoded here: the caller decodes them (io::decode_image), so
// that they meet the decoders every other input meets. Memory: one episode's record at a time
// (a shard's record is read whole, as TFRecord framing and its CRC require). Messages name the
// shard, the record and the feature: "'x.tfrecord' record 1 has no feature 'steps/image'; its
// bytes features: 'steps/observation/image', ...".

#include <memory>
#include <string>
#include <vector>

#include "eq/dataset/tfrecord.hpp"
#include "tensorflow/core/example/example.pb.h"

namespace eq::dataset {

// The bytes list of feature `key` of `example`. Throws eq::Error "WHERE has no feature 'KEY';
// its bytes features: ..." or "WHERE feature 'KEY' is not a bytes list of encoded images".
tensorflow::BytesList& rlds_image_list(tensorflow::Example& example, const std::string& key,
                                       const std::string& where);

// Every step's encoded image of feature `key` in every episode of a list of shards, in order
// (shards as given, records and steps in order), one at a time: what eq-fit --dataset rlds
// reads.
class RldsImageSource {
 public:
  // `every` takes steps 0, N, 2N, ... of each episode. Nothing is opened before next().
  RldsImageSource(std::vector<std::string> shards, std::string key, int every = 1);

  // The next step's encoded image into `encoded` and its place into `label` ("'x.tfrecord'
  // record 2 step 3 'steps/observation/image'"), or false at the end. Throws eq::Error for a
  // shard that cannot be read (a bad CRC, a record cut short), a record that is not a
  // tf.train.Example, a missing feature or an empty image.
  bool next(std::string& encoded, std::string& label);

 private:
  std::vector<std::string> m_shards;
  std::string m_key;
  int m_every;
  std::size_t m_shard_index = 0;
  std::unique_ptr<TfRecordReader> m_reader;
  tensorflow::Example m_episode;
  tensorflow::BytesList* m_list = nullptr;  // the feature's list in m_episode
  std::string m_where;                      // the record's place, "'x.tfrecord' record 2"
  int m_steps = 0;  // of the current episode; m_step >= m_steps: read the next record
  int m_step = 0;
};

}  // namespace eq::dataset
