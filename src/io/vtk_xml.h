// io/vtk_xml.h — one VTK XML file written the way every tabletsim frame is: zlib-compressed
// appended binary, made in memory and written out whole. Include only from io/*.cpp.
#pragma once

#include <vtkDataObject.h>
#include <vtkNew.h>
#include <vtkXMLWriter.h>

#include <string>

#include "core/errors.h"
#include "io/output_file.h"

namespace tabletsim {

/// Writes data with a new Writer (vtkXMLPolyDataWriter, vtkXMLImageDataWriter, …) to path, through
/// writeFileAtomically. Throws IoError naming the file.
template <class Writer>
void writeVtkXmlAtomically(vtkDataObject* data, const std::string& path) {
    vtkNew<Writer> w;
    w->WriteToOutputStringOn();
    w->SetInputData(data);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    w->SetCompressorTypeToZLib();
    if (w->Write() != 1) throw IoError(path + ": VTK could not make the file in memory");
    writeFileAtomically(path, w->GetOutputString());
}

}  // namespace tabletsim
