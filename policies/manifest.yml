# Which shipped card each figure cell and the demo use (uavsb3.schedulers.manifest).
# For a cell (family, preset, k, U) the first entry that matches serves it; sha256 is the
# zip's, so a replaced zip fails loudly instead of changing a figure. Written by
# uavsb3.schedulers.manifest.write_manifest; tests/test_manifest.py checks it.
# 'lineage' lists parents of those cards that serve no cell (their files are in lineage/).
version: 1
cards:
- {family: mlp_dagger, preset: paper-uniform, k: 0.5, n_uavs: 4-40, card: mlp_dagger-paper-uniform-U4-40-k0.5, sha256: dd8971586af549496e3e44e95804092fda712c9f52cff5d8b82a8738bfaea556}
- {family: mlp_dagger, preset: paper-uniform, k: 1.0, n_uavs: [12], card: mlp_dagger-paper-uniform-U12-k1, sha256: d8e5f8cc13efa29fc4589be421b54f49c085047364d10414de3bbbb14b6d387b}
- {family: mlp_dagger, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: mlp_dagger-paper-uniform-U4-40-k1, sha256: 5fb1de55f8f69d215c377ce579b57342774bf67e8ff40cfb32a6b6cac580935b}
- {family: mlp_dagger, preset: paper-uniform, k: 2.0, n_uavs: 4-40, card: mlp_dagger-paper-uniform-U4-40-k2, sha256: 30b2482f37e2d2d1354e9b1956b2d43adf98eaa988b4567967bfd1101fdfe67d}
- {family: mlp_dagger, preset: paper-clustered, k: 0.5, n_uavs: 4-40, card: mlp_dagger-paper-clustered-U4-40-k0.5, sha256: 85a20638f0958947bea59cf4af15d676a9056b2afd1664e091a726dea3ff0b3d}
- {family: mlp_dagger, preset: paper-clustered, k: 1.0, n_uavs: [12], card: mlp_dagger-paper-clustered-U12-k1, sha256: 8213dd21d50d9784161977cb934e1cb82bdf20da0b12a82414187bc8fa2ece20}
- {family: mlp_dagger, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: mlp_dagger-paper-clustered-U4-40-k1, sha256: ce263f39f44c966213ca1129d15aafe8a55e63187d1adde38fe743cadc81c0b1}
- {family: mlp_dagger, preset: paper-clustered, k: 2.0, n_uavs: 4-40, card: mlp_dagger-paper-clustered-U4-40-k2, sha256: 10dbb3ea5e24e5529c2ad4583a79456d3547a84db96f286a689b54678d2d0a4b}
- {family: mlp_exit, preset: paper-uniform, k: 0.5, n_uavs: 4-40, card: mlp_exit-paper-uniform-U4-40-k0.5, sha256: a8f0fb5c899259d1f59634ef06729587870d364444671065c113004db5dc0c1c}
- {family: mlp_exit, preset: paper-uniform, k: 1.0, n_uavs: [12], card: mlp_exit-paper-uniform-U12-k1, sha256: ab3e791f479933980186d9304f017608b0f349c63ff5b468192d099f076cac02}
- {family: mlp_exit, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: mlp_exit-paper-uniform-U4-40-k1, sha256: 0867b7f69f5649ab1c7232cea4de4510bd8f8aba8c686ef0a30fc6954858b48d}
- {family: mlp_exit, preset: paper-uniform, k: 2.0, n_uavs: 4-40, card: mlp_exit-paper-uniform-U4-40-k2, sha256: 8e81d432f3d3784a15521cf9cf8c9b4ed1ad6bd741a40dcf7c786eb9ec68323a}
- {family: mlp_exit, preset: paper-clustered, k: 0.5, n_uavs: 4-40, card: mlp_exit-paper-clustered-U4-40-k0.5, sha256: 5ee58b1dbf6d38634becf2c916b40c8a2556b7563968dd0ae7359d5a599bcc7f}
- {family: mlp_exit, preset: paper-clustered, k: 1.0, n_uavs: [12], card: mlp_exit-paper-clustered-U12-k1, sha256: 3cf91a01df58a0627634595177abba7b71a1ef09b3b729f33f40b8d2bf77bb3f}
- {family: mlp_exit, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: mlp_exit-paper-clustered-U4-40-k1, sha256: 4b3ef172b447ad3bdcf506030d698d7e9b315fd4d61390b74a490eba0f6f6698}
- {family: mlp_exit, preset: paper-clustered, k: 2.0, n_uavs: 4-40, card: mlp_exit-paper-clustered-U4-40-k2, sha256: 8ffda5c26ca8fda10a30d740fa387df0a14f1c9561636b0a53764d09280ddd05}
- {family: dual_dagger, preset: paper-uniform, k: 0.5, n_uavs: 4-40, card: dual_dagger-paper-uniform-U4-40-k0.5, sha256: b5b4b79a03a7f06f112f6d3510cdb50944d2b77d3ecd26db5f0c17daefe538d9}
- {family: dual_dagger, preset: paper-uniform, k: 1.0, n_uavs: [12], card: dual_dagger-paper-uniform-U12-k1, sha256: 40fbbe6abcbd41766a62196ba4191eea17acad080f755117fdcc2d0eb143033c}
- {family: dual_dagger, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: dual_dagger-paper-uniform-U4-40-k1, sha256: 3a0a2ce417e4c16934caf1f773a0eb4c0ba33eebb3f13bc400597fe7e5b83576}
- {family: dual_dagger, preset: paper-uniform, k: 2.0, n_uavs: 4-40, card: dual_dagger-paper-uniform-U4-40-k2, sha256: 687338198ff4b38f568f127072b64f2e946a11e29a5db70fee79fcc48554d9b2}
- {family: dual_dagger, preset: paper-clustered, k: 0.5, n_uavs: 4-40, card: dual_dagger-paper-clustered-U4-40-k0.5, sha256: 4ac91640f34da5dae9aa5d1dfa7e698d31d65a7355780268a3af8c75b5444009}
- {family: dual_dagger, preset: paper-clustered, k: 1.0, n_uavs: [12], card: dual_dagger-paper-clustered-U12-k1, sha256: 4e53b61154eb5bfb7e982dac9be27ada203b16224ad489a004960c61e417aec0}
- {family: dual_dagger, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: dual_dagger-paper-clustered-U4-40-k1, sha256: 95d3b70c48ff32d5e18a20bc30322846c0dd7baaa7129c110a280810d4d4e7be}
- {family: dual_dagger, preset: paper-clustered, k: 2.0, n_uavs: 4-40, card: dual_dagger-paper-clustered-U4-40-k2, sha256: 3c981ef84b759bfe7a21ffc40786b38e9ccd942d86f8fdda8e0622e66ac461aa}
- {family: dual_exit, preset: paper-uniform, k: 0.5, n_uavs: 4-40, card: dual_exit-paper-uniform-U4-40-k0.5, sha256: 7ce16119aac0605579fd612f088dfb9e30c2a6e2af5138808ed009422ea28a06}
- {family: dual_exit, preset: paper-uniform, k: 1.0, n_uavs: [12], card: dual_exit-paper-uniform-U12-k1, sha256: 90b8d13dd76e8cafb9b3543c54cfd5de70914a4ccaecce13057af549f65d8377}
- {family: dual_exit, preset: paper-uniform, k: 1.0, n_uavs: [24], card: dual_exit-paper-uniform-U24-k1, sha256: 3a43ed763d0580e24ad63763fb5b3a03f400686e03a8660fa0c0b6fc75c4524a}
- {family: dual_exit, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: dual_exit-paper-uniform-U4-40-k1, sha256: 98a8317e6e1bc483c582a644f1daae8e1e3fc7b41c719e9a90c45d046b6a8d92}
- {family: dual_exit, preset: paper-uniform, k: 2.0, n_uavs: 4-40, card: dual_exit-paper-uniform-U4-40-k2, sha256: 89b17db8dc1316c32dc100e06630471a8f24addc139be16750eafaecc290385b}
- {family: dual_exit, preset: paper-clustered, k: 0.5, n_uavs: 4-40, card: dual_exit-paper-clustered-U4-40-k0.5, sha256: 291f6deebf4144857d70c291d37fa0646bb9cdf4da434079d08b4d453fe03e1f}
- {family: dual_exit, preset: paper-clustered, k: 1.0, n_uavs: [12], card: dual_exit-paper-clustered-U12-k1, sha256: 340aa8ed26024b6b9f42d845cb0be8b23c4c042f5ce04091618ca45771037f58}
- {family: dual_exit, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: dual_exit-paper-clustered-U4-40-k1, sha256: d2d4d2432e83138e4bba06a0cc164fdeada24b1233db4c9058fd3c9d17c70547}
- {family: dual_exit, preset: paper-clustered, k: 2.0, n_uavs: 4-40, card: dual_exit-paper-clustered-U4-40-k2, sha256: 42ff421d985ef661fa14cff751a0be4323afa4741251bf46d70fe1f181c41252}
- {family: a2c_lstm, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: a2c_lstm-paper-uniform-U12-k1, sha256: 00d778c500a917c6ee4d8a312be0b470c2a8c5d4a20c968dfcb54b11f8b463ce}
- {family: a2c_lstm, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: a2c_lstm-paper-clustered-U12-k1, sha256: 0cf489f739e42e687e964cd33d58579ee5c30c9b7205ae9019343518d3bbb045}
- {family: drqn, preset: paper-uniform, k: 0.5, n_uavs: 4-40, card: drqn-paper-uniform-U12-k0.5, sha256: d8115468925f2f15562cc9629539f9381d5643e2a0f504f45f8b9b39868f9e3e}
- {family: drqn, preset: paper-uniform, k: 1.0, n_uavs: 4-40, card: drqn-paper-uniform-U12-k1, sha256: 375abc6a0c0ce340140dc2c06d4e5f8da504ed4db056d9098059a841b4bee219}
- {family: drqn, preset: paper-uniform, k: 2.0, n_uavs: 4-40, card: drqn-paper-uniform-U12-k2, sha256: 7811ab7bc71a3d1942b3c5e0b6ed15707111e784a6ea032db16976958a1079ee}
- {family: drqn, preset: paper-clustered, k: 0.5, n_uavs: 4-40, card: drqn-paper-clustered-U12-k0.5, sha256: b6fbddb75e6ce0b1a3d848d1c9b9bc2ccd80be0c786f80f1d8fcc7f979723c4f}
- {family: drqn, preset: paper-clustered, k: 1.0, n_uavs: 4-40, card: drqn-paper-clustered-U12-k1, sha256: 541200ecc60110727831e7c7c2a77333bd7ad008ed00c9b7a4d6a47876daa2ba}
- {family: drqn, preset: paper-clustered, k: 2.0, n_uavs: 4-40, card: drqn-paper-clustered-U12-k2, sha256: 0f6b91c236801ed6bd24869bee678b635b880c5e24059e7ffa817feaed8c3e18}
lineage:
- {card: mlp_dagger-paper-uniform-U24-k1-65b6a7c3ac9d, sha256: 65b6a7c3ac9de5f363c63b6b853a7dc0531b4f1cb20a772909d30a2f0a1ab20c}
- {card: dual_dagger-paper-uniform-U24-k1-73bbd6884e41, sha256: 73bbd6884e41869371c84c497dac8d7a48307538ea62849f0cbf408c9d438a31}
- {card: mlp_dagger-paper-uniform-U4-40-k1-356b712ad4fb, sha256: 356b712ad4fb0bb0591517898f799da04e513ed3643413b9b50a9cbc6512c47b}
- {card: dual_dagger-paper-uniform-U4-40-k1-bcc802bd5f7e, sha256: bcc802bd5f7e7cc55ae809db8717d8fa04534035bec9166e9894a4964753f105}
- {card: mlp_dagger-paper-uniform-U4-40-k1-54a6f7fcd2b9, sha256: 54a6f7fcd2b9e5c09fa500c108468d818d17bceaf18a1345847da6246b84ff28}
