// arap_gs._cpu_level: the x86-64 instruction-set level this CPU runs, read with CPUID
// (GCC's __builtin_cpu_supports, which also checks that the system saves the AVX
// registers). arap_gs/engine_choice.py asks it before loading an engine, so it uses
// nothing but the Python C API and is built for the baseline, x86-64-v2.
#include <Python.h>

namespace {

PyObject* runs_x86_64_v3(PyObject*, PyObject*) {
  __builtin_cpu_init();
  return PyBool_FromLong(__builtin_cpu_supports("x86-64-v3") ? 1 : 0);
}

PyMethodDef methods[] = {
    {"runs_x86_64_v3", runs_x86_64_v3, METH_NOARGS,
     "True when this CPU has every x86-64-v3 feature (AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE) and the "
     "system saves the AVX registers."},
    {nullptr, nullptr, 0, nullptr}};

PyModuleDef module = {PyModuleDef_HEAD_INIT, "_cpu_level",
                      "The x86-64 level of this CPU (CPUID), for choosing the engine build.", -1, methods,
                      nullptr, nullptr, nullptr, nullptr};

}  // namespace

PyMODINIT_FUNC PyInit__cpu_level() { return PyModule_Create(&module); }
