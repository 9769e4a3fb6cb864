# kubectl apply -k deploy/
# Set the image the cluster pulls here (or: cd deploy && kustomize edit set image laserkin=REGISTRY/laserkin:TAG).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
images:
  - name: laserkin
    newName: laserkin
    newTag: latest
