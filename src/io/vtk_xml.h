// io/vtk_xml.h — one VTK XML file written the way every tabletsim frame is: zlib-compressed
// appended binary, made in memory and written out whole. Include only from io/*.cpp.
#pragma once

#include <vtkDataObject.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkStringArray.h>
#include <vtkXMLWriter.h>

#include <string>
#include <utility>
#include <vector>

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

/// An array's name and its unit ("-" for counts, labels and ratios).
using ArrayUnits = std::vector<std::pair<std::string, std::string>>;

/// The unit of a simulated force: the press's force is this over the ForceScale field.
inline const std::string kSimulatedNewton = "N (simulated; press-equivalent = value / ForceScale)";
/// The unit of a stress from simulated forces.
inline const std::string kSimulatedPascal = "Pa (simulated; press-equivalent = value / ForceScale)";

/// The file's field data: "Units", one "array: unit" entry per array, and "ForceScale", the
/// simulated / press force ratio (docs/model.md §7), so a file read alone says what its numbers
/// are.
inline void addUnits(vtkDataObject* data, const ArrayUnits& units, double forceScale) {
    vtkNew<vtkStringArray> entries;
    entries->SetName("Units");
    for (const auto& [name, unit] : units) entries->InsertNextValue(name + ": " + unit);
    data->GetFieldData()->AddArray(entries);
    vtkNew<vtkDoubleArray> scale;
    scale->SetName("ForceScale");
    scale->InsertNextValue(forceScale);
    data->GetFieldData()->AddArray(scale);
}

}  // namespace tabletsim
