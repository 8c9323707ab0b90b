"""Every function id of the contract mapped to a callable `f(inputs, params) -> outputs`:
`inputs` a dict of float32 numpy arrays named as the golden case names them, `params` a dict
of numbers, booleans and strings (a param the case leaves out takes its default), `outputs` a
dict of numpy arrays named as the contract names them.

To verify your own implementation (PyTorch, JAX, ...), put your callables in place of these:

    from monodepth_contract.registry import REGISTRY
    REGISTRY["ssim_loss"] = lambda inputs, params: {"out": my_ssim(inputs["x"], inputs["y"])}
"""

from monodepth_contract import depth_repr, geometry, loss, masks, metrics, photometric, row_loss

REGISTRY = {}
for module in (depth_repr, metrics, geometry, photometric, masks, loss, row_loss):
    for function_id, function in module.FUNCTIONS.items():
        assert function_id not in REGISTRY, function_id
        REGISTRY[function_id] = function
