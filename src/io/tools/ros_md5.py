import sys, hashlib, genmsg, genmsg.msg_loader as ml, genmsg.gentools as gt
def md5_of_full_text(datatype, full_text):
    ctx = genmsg.MsgContext.create_default()
    parts = full_text.split('\n' + '='*80 + '\n')
    main = parts[0]
    deps = []
    for p in parts[1:]:
        first, _, body = p.partition('\n')
        assert first.startswith('MSG: '), first
        deps.append((first[5:].strip(), body))
    # register deps in reverse order (deepest last in text)
    for name, body in reversed(deps):
        spec = ml.load_msg_from_string(ctx, body, name)
        ctx.register(name, spec)
    spec = ml.load_msg_from_string(ctx, main, datatype)
    ctx.register(datatype, spec)
    return gt.compute_md5(ctx, spec)
if __name__ == '__main__':
    print(md5_of_full_text(sys.argv[1], open(sys.argv[2]).read()))
