// Unix compress (.Z): LZW with codes of 9 to maxbits bits, packed least significant bit first.
// The compressor writes codes in groups of eight; when the code width grows, or a CLEAR code
// (256, block mode) resets the table, the rest of the current group is padding. That padding
// rule is what makes a hand-written decoder go wrong, so it is spelled out below.
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"

#include <cstdint>
#include <vector>

namespace gnssray {

std::string uncompressLzw(std::string_view data, const std::string& source) {
  if (data.size() < 3 || static_cast<unsigned char>(data[0]) != 0x1f || static_cast<unsigned char>(data[1]) != 0x9d) {
    throw InputError(source, 0, "expected a Unix compress (.Z) stream starting with bytes 1f 9d");
  }
  const unsigned flags = static_cast<unsigned char>(data[2]);
  const int maxBits = static_cast<int>(flags & 0x1f);
  const bool blockMode = (flags & 0x80) != 0;
  if (maxBits < 9 || maxBits > 16) {
    throw InputError(source, 0,
                     "Unix compress header: code width " + std::to_string(maxBits) + " bits, expected 9 to 16");
  }
  const std::uint8_t* in = reinterpret_cast<const std::uint8_t*>(data.data()) + 3;
  const std::uint64_t totalBits = static_cast<std::uint64_t>(data.size() - 3) * 8;
  constexpr int kClear = 256;
  const std::uint32_t maxMaxCode = 1u << maxBits;

  std::vector<std::uint16_t> prefix(maxMaxCode, 0);
  std::vector<std::uint8_t> suffix(maxMaxCode, 0);
  for (int c = 0; c < 256; ++c) {
    suffix[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(c);
  }
  int nBits = 9;
  std::uint32_t maxCode = (1u << nBits) - 1;
  std::uint32_t freeEnt = blockMode ? 257 : 256;
  std::uint64_t bitPos = 0;
  std::uint64_t segmentStart = 0; // where the codes of the current width began (bits)
  // Skips the padding up to the end of the current group of eight codes of nBits bits.
  const auto alignGroup = [&] {
    const std::uint64_t group = static_cast<std::uint64_t>(nBits) * 8;
    const std::uint64_t rel = bitPos - segmentStart;
    bitPos = segmentStart + (rel + group - 1) / group * group;
    segmentStart = bitPos;
  };

  std::string out;
  out.reserve(data.size() * 4);
  std::string stack;
  int oldCode = -1;
  std::uint8_t finChar = 0;
  while (true) {
    if (freeEnt > maxCode && nBits < maxBits) {
      alignGroup();
      ++nBits;
      maxCode = nBits == maxBits ? maxMaxCode : (1u << nBits) - 1;
    }
    if (bitPos + static_cast<std::uint64_t>(nBits) > totalBits) {
      break; // end of the stream (the last byte may hold a partial code)
    }
    std::uint32_t code = 0;
    for (int b = 0; b < nBits; ++b) {
      const std::uint64_t p = bitPos + static_cast<std::uint64_t>(b);
      code |= static_cast<std::uint32_t>((in[p >> 3] >> (p & 7)) & 1u) << b;
    }
    bitPos += static_cast<std::uint64_t>(nBits);
    if (oldCode == -1) {
      if (code >= 256) {
        throw InputError(source, 0,
                         "corrupt Unix compress stream: first code " + std::to_string(code) + " is not a byte");
      }
      finChar = static_cast<std::uint8_t>(code);
      oldCode = static_cast<int>(code);
      out.push_back(static_cast<char>(finChar));
      continue;
    }
    if (code == kClear && blockMode) {
      alignGroup();
      nBits = 9;
      maxCode = (1u << nBits) - 1;
      freeEnt = 256; // the next entry (256) is never referenced; 257 on is the new table
      continue;
    }
    const std::uint32_t inCode = code;
    stack.clear();
    if (code >= freeEnt) {
      if (code > freeEnt) {
        throw InputError(source, 0,
                         "corrupt Unix compress stream at byte " + std::to_string(bitPos / 8 + 3) + ": code " +
                             std::to_string(code) + " not yet defined");
      }
      stack.push_back(static_cast<char>(finChar)); // the KwKwK case: the string being defined
      code = static_cast<std::uint32_t>(oldCode);
    }
    while (code >= 256) {
      stack.push_back(static_cast<char>(suffix[code]));
      code = prefix[code];
    }
    finChar = suffix[code];
    stack.push_back(static_cast<char>(finChar));
    out.append(stack.rbegin(), stack.rend());
    if (out.size() > kMaxInflatedBytes) {
      // One code can stand for a string of up to 65,536 bytes: a small stream could fill memory.
      throw InputError(source, 0,
                       "Unix compress data inflates to more than " + std::to_string(kMaxInflatedBytes >> 20) +
                           " MiB (the cap of compressed input)");
    }
    if (freeEnt < maxMaxCode) {
      prefix[freeEnt] = static_cast<std::uint16_t>(oldCode);
      suffix[freeEnt] = finChar;
      ++freeEnt;
    }
    oldCode = static_cast<int>(inCode);
  }
  return out;
}

std::string readDecompressedFile(const std::filesystem::path& path) {
  std::string data = readTextFile(path); // inflates gzip
  if (data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f && static_cast<unsigned char>(data[1]) == 0x9d) {
    return uncompressLzw(data, path.string());
  }
  return data;
}

} // namespace gnssray
