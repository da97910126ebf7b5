"""The type stubs that ship in the wheel describe the module: the same classes, methods
and functions, with the same parameters."""

import ast
import inspect
import pathlib

import loadplan
from loadplan import _loadplan

STUBS = pathlib.Path(loadplan.__file__).with_name("_loadplan.pyi")
EXCEPTION_MEMBERS = {"args", "with_traceback", "add_note", "stage", "message", "report"}


def parameters(function: ast.FunctionDef):
    args = function.args
    return [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs if a.arg != "self"]


def runtime_parameters(obj):
    try:
        return [p for p in inspect.signature(obj).parameters if p not in ("self", "cls")]
    except (TypeError, ValueError):
        return None  # no text signature (properties)


def test_the_stubs_and_the_module_name_the_same_things():
    tree = ast.parse(STUBS.read_text())
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    public = {n for n in dir(_loadplan) if not n.startswith("_")}
    assert public == set(functions) | set(classes)
    for name, stub in functions.items():
        assert runtime_parameters(getattr(_loadplan, name)) == parameters(stub), name
    for name, stub in classes.items():
        cls = getattr(_loadplan, name)
        methods = {i.name: i for i in stub.body if isinstance(i, ast.FunctionDef)}
        members = {m for m in dir(cls) if not m.startswith("_")}
        described = {m for m in methods if not m.startswith("_")}
        if issubclass(cls, BaseException):
            # BaseException's own members; PlanningFailed's attributes are set when it is
            # raised (test_errors.py), and the stubs declare them.
            members -= EXCEPTION_MEMBERS
            assert {a.target.id for a in stub.body if isinstance(a, ast.AnnAssign)} <= EXCEPTION_MEMBERS
        assert members == described, name
        for method, item in methods.items():
            if method == "__init__":
                assert runtime_parameters(cls) == parameters(item), name
            elif not any(isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list) \
                    and not any(isinstance(d, ast.Attribute) for d in item.decorator_list):
                assert runtime_parameters(getattr(cls, method)) == parameters(item), (name, method)
