// The XMP packet of an image file (Adobe's XML metadata: where 360 cameras and Google's Photo
// Sphere format put the GPano fields), found without decoding the image: JPEG's APP1 segments
// ("http://ns.adobe.com/xap/1.0/"), PNG's iTXt chunk "XML:com.adobe.xmp" (uncompressed), and for
// any other format the first packet ("<x:xmpmeta ... </x:xmpmeta>") in the file's first 16 MiB.
// OpenImageIO reads XMP too but keeps only the tags it knows, which GPano's are not.
#pragma once

#include <string>

namespace occ {

// The packet's XML text, or an empty string when the file has none, cannot be opened, or is
// malformed where the packet should be: metadata is optional and never fails a read.
std::string readXmpPacket(const std::string& path);

// The first XMP packet inside `bytes` (the generic scan above), or an empty string.
std::string findXmpPacket(const std::string& bytes);

}  // namespace occ
