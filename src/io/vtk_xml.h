// io/vtk_xml.h — one VTK XML file written the way every tabletsim frame is: zlib-compressed
// appended binary, to a temporary name, then renamed into place. Include only from io/*.cpp.
#pragma once

#include <vtkDataObject.h>
#include <vtkNew.h>
#include <vtkXMLWriter.h>

#include <filesystem>
#include <string>

#include "core/errors.h"

namespace tabletsim {

/// Writes data with a new Writer (vtkXMLPolyDataWriter, vtkXMLImageDataWriter, …) to path via
/// path.tmp and a rename. Throws IoError naming the file.
template <class Writer>
void writeVtkXmlAtomically(vtkDataObject* data, const std::string& path) {
    const std::string tmp = path + ".tmp";
    vtkNew<Writer> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(data);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    w->SetCompressorTypeToZLib();
    if (w->Write() != 1)
        throw IoError(path +
                      ": VTK could not write the file; check free disk space and permissions");
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec)
        throw IoError(path + ": cannot move the finished file into place (" + ec.message() + ")");
}

}  // namespace tabletsim
